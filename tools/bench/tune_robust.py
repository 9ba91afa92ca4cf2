#!/usr/bin/env python3
"""Random search around a controller profile's gains against the robust profile's goals.

Each candidate is the profile with some gains changed (each within the bounds of BOUNDS in this
file), written to a copy of the profiles file. A candidate whose smallest phase margin
(amsys-design, with rotor lag 25/50 ms and 5 periods of delay, and without) falls below the floor
(default: the starting profile's) is not flown. The others are flown by amsys-sim on the paper
scenario with that lag and delay, on the nominal vehicle (seeds 1-3) and on every shipped
perturbation (deploy/config/vehicles/), and on the nominal vehicle without lag or delay. The score
adds what a candidate misses of the goals of docs/control.md §10.5 (no divergence, no limit
violation, EE RMS < 1 cm, max < 4 cm, back within 1 cm < 2 s after each event; without lag and
delay an RMS no worse than 10 % above the reference profile's); 0 is every goal met. Deterministic
for --seed. Bounded: at most --count candidates, two amsys-sim runs at a time.

  tools/bench/tune_robust.py [--profile robust] [--reference tuned] [--count 100] [--seed 1]
      [--margin 0] [--clip-weight 0] [--min-phase LAGGED NONE] [--config FILE] [--out DIR]
      [--build DIR]

Prints one line per candidate that improves on the best so far, and at the end the best
candidate's changes and its table; DIR/best.yaml is the profiles file with them.
"""
import argparse
import concurrent.futures
import copy
import json
import os
import random
import shutil
import subprocess
import sys

import yaml

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))

# (path in the profile, low, high); a pole follows alpha + 2 beta of its axis.
BOUNDS = [
    (("axes", "z", "dob"), 30.0, 100.0),
    (("axes", "z", "beta"), 4.0, 11.0),
    (("axes", "psi", "dob"), 10.0, 40.0),
    (("axes", "psi", "beta"), 1.0, 4.0),
    (("axes", "theta", "dob"), 150.0, 400.0),
    (("axes", "theta", "beta"), 10.0, 20.0),
    (("axes", "x", "beta"), 2.5, 3.5),
    (("axes", "theta1", "beta"), 3.0, 8.0),
    (("axes", "theta2", "beta"), 3.0, 8.0),
    (("actuator_model", "attitude_lag_ms"), 70.0, 130.0),
    (("actuator_model", "rotor_lag_ms"), 30.0, 50.0),
]
# Axes that take the same value as another (roll as pitch, y as x).
TWINS = {("axes", "phi"): ("axes", "theta"), ("axes", "y"): ("axes", "x")}


def set_in(d, path, value):
    for k in path[:-1]:
        d = d[k]
    d[path[-1]] = value


def get_in(d, path):
    for k in path:
        d = d[k]
    return d


def candidate(profile, rng, spread):
    p = copy.deepcopy(profile)
    changes = {}
    for path, lo, hi in BOUNDS:
        if rng.random() > 0.5:
            continue
        now = float(get_in(p, path))
        v = now * (1.0 + rng.uniform(-spread, spread))
        v = round(min(hi, max(lo, v)), 3)
        set_in(p, path, v)
        changes[".".join(path)] = v
    for twin, src in TWINS.items():
        for k in ("dob", "beta"):
            set_in(p, twin + (k,), get_in(p, src + (k,)))
    for axis in p["axes"].values():
        axis["pole"] = axis["alpha"] + 2 * axis["beta"]
    return p, changes


def runs():
    vehicles = sorted(os.listdir(os.path.join(ROOT, "deploy", "config", "vehicles")))
    lagged = ["--rotor-lag", "25,50", "--loop-delay", "5"]
    out = [("nominal seed %d" % s, lagged + ["--seed", str(s)], True) for s in (1, 2, 3)]
    for v in vehicles:
        f = os.path.join(ROOT, "deploy", "config", "vehicles", v)
        out.append((v[:-5], lagged + ["--plant-vehicle", f], True))
    out.append(("nominal, no lag or delay", [], False))
    return out


def fly(args):
    sim, config, profile, extra, folder = args
    cmd = [sim, "--scenario", os.path.join(ROOT, "deploy", "scenarios", "paper.yaml"),
           "--profile", profile, "--out", folder, "--quiet", "--decimate", "1000"]
    if config:
        cmd += ["--config", config]
    shutil.rmtree(folder, ignore_errors=True)
    subprocess.run(cmd + extra, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=False)
    try:
        with open(os.path.join(folder, "metrics.json")) as f:
            m = json.load(f)
    except (OSError, ValueError):
        return None
    rec = [r["under_1cm_s"] for r in m["recovery"] if r["under_1cm_s"] is not None]
    return {
        "diverged": m["diverged"],
        "violations": m["limit_violation_steps"],
        "rms_mm": 1e3 * m["overall"]["ee_position_rms_m"],
        "max_cm": 1e2 * m["overall"]["ee_position_max_m"],
        "rec_s": max(rec) if len(rec) == len(m["recovery"]) else 99.0,
        "clipped": m["clamps"]["last_guard_steps"],
    }


def smallest_phase_margin(design, config, profile, plant_args):
    """The smallest phase margin of every loop with the actuator (amsys-design), in degrees."""
    out = subprocess.run([design, "--profile", profile, "--config", config] + plant_args,
                         capture_output=True, text=True, check=False).stdout
    try:
        d = json.loads(out)
    except ValueError:
        return -180.0
    found = [a["margins_with_actuator"]["min_phase_margin_deg"] for a in d["axes"]
             if a["axis"] not in ("x", "y") and "margins_with_actuator" in a]
    for k in ("cascade_margins_with_actuator", "cascade_outer_margins_with_actuator"):
        found.append(d[k]["x_theta"]["min_phase_margin_deg"])
    return min(found)


MARGIN_CASES = {"lag 25/50 ms, delay 5": ["--plant-rotor-lag", "25,50", "--plant-loop-delay", "5"],
                "no lag or delay": ["--plant-rotor-lag", "0,0", "--plant-loop-delay", "0"]}


def margins_of(design, config, profile):
    return {k: smallest_phase_margin(design, config, profile, v) for k, v in MARGIN_CASES.items()}


def evaluate(pool, sim, config, profile, folder, reference_rms, margin, clip_weight):
    plan = runs()
    jobs = [(sim, config, profile, extra, os.path.join(folder, "%d" % i))
            for i, (_, extra, _) in enumerate(plan)]
    results = list(pool.map(fly, jobs))
    score = 0.0
    rows = []
    lag_max = []
    for (name, _, lagged), r in zip(plan, results):
        rows.append((name, r))
        if lagged and r is not None:
            lag_max.append(r["max_cm"])
        if r is None or r["diverged"]:
            score += 100.0
            continue
        score += 10.0 * (r["violations"] > 0)
        score += clip_weight * r["clipped"]
        if lagged:
            score += max(0.0, r["max_cm"] - 4.0 * (1 - margin)) * 5
            score += max(0.0, r["rec_s"] - 2.0 * (1 - margin)) * 5
            score += max(0.0, r["rms_mm"] - 10.0 * (1 - margin))
        elif reference_rms:
            score += max(0.0, r["rms_mm"] / reference_rms - (1 + 0.10 * (1 - margin))) * 20
    # Tie-break towards margin: the mean of the lagged maxima.
    return score, (sum(lag_max) / len(lag_max) if lag_max else 99.0), rows


def write_profiles(profiles, name, profile, path):
    """The profiles file with `name` replaced by `profile`, written to `path`."""
    doc = copy.deepcopy(profiles)
    doc["profiles"][name] = profile
    with open(path, "w") as f:
        yaml.safe_dump(doc, f, sort_keys=False)


def changed(start, best):
    """The searched gains whose value differs between two profiles, by their dotted path."""
    return {".".join(path): get_in(best, path) for path, _, _ in BOUNDS
            if get_in(best, path) != get_in(start, path)}


def table(rows, reference_rms):
    lines = ["| run | outcome | violations | EE RMS | EE max | slowest back within 1 cm | "
             "steps clipped by the last guard |", "|---|---|---|---|---|---|---|"]
    for name, r in rows:
        if r is None:
            lines.append("| %s | did not run | | | | | |" % name)
            continue
        lines.append("| %s | %s | %d | %.2f mm | %.2f cm | %.2f s | %d |" % (
            name, "diverged" if r["diverged"] else "no divergence", r["violations"],
            r["rms_mm"], r["max_cm"], r["rec_s"], r["clipped"]))
    lines.append("")
    lines.append("reference profile, nominal, no lag or delay: %.2f mm RMS" % reference_rms)
    return "\n".join(lines)


def fail(message):
    print("tune_robust.py: error: " + message, file=sys.stderr)
    sys.exit(2)


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--profile", default="robust", help="profile searched around (default robust)")
    ap.add_argument("--reference", default="tuned",
                    help="profile whose RMS without lag or delay is the 10 %% bound's base")
    ap.add_argument("--count", type=int, default=100, help="candidates tried (default 100)")
    ap.add_argument("--seed", type=int, default=1, help="the search's random seed")
    ap.add_argument("--spread", type=float, default=0.3, help="relative step of a change")
    ap.add_argument("--margin", type=float, default=0.0,
                    help="goals tightened by this fraction (0.05: max 3.8 cm, 1.9 s, 9.5 mm, 9.5 %%)")
    ap.add_argument("--clip-weight", type=float, default=0.0,
                    help="score per step the last guard clipped (a saturated rotor request)")
    ap.add_argument("--min-phase", type=float, nargs=2, metavar=("LAGGED", "NONE"),
                    help="phase margin floors in degrees (default: the starting profile's)")
    ap.add_argument("--config", default=os.path.join(ROOT, "deploy", "config", "controller.yaml"),
                    help="profiles file to start from (default deploy/config/controller.yaml)")
    ap.add_argument("--out", default=os.path.join(os.environ.get("TMPDIR", "/tmp"), "amsys-tune"),
                    help="working folder (default $TMPDIR/amsys-tune)")
    ap.add_argument("--build", default=os.path.join(ROOT, "build"),
                    help="build folder with bin/amsys-sim and bin/amsys-design")
    a = ap.parse_args()
    sim = os.path.join(a.build, "bin", "amsys-sim")
    if not os.access(sim, os.X_OK):
        fail("%s not built (run deploy/setup.sh)" % sim)
    design = os.path.join(a.build, "bin", "amsys-design")
    if a.count < 0:
        fail("--count must be >= 0")
    try:
        with open(a.config) as f:
            profiles = yaml.safe_load(f)
    except (OSError, yaml.YAMLError) as e:
        fail("cannot read the profiles file %s: %s" % (a.config, e))
    if not isinstance(profiles, dict) or "profiles" not in profiles:
        fail("%s has no 'profiles' map" % a.config)
    for name in (a.profile, a.reference):
        if name not in profiles["profiles"]:
            fail("no profile '%s' in %s" % (name, a.config))
    os.makedirs(a.out, exist_ok=True)
    rng = random.Random(a.seed)
    with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
        ref = fly((sim, a.config, a.reference, [], os.path.join(a.out, "reference")))
        reference_rms = ref["rms_mm"] if ref else 0.0
        start_profile = profiles["profiles"][a.profile]
        best_profile = start_profile
        best = evaluate(pool, sim, a.config, a.profile, os.path.join(a.out, "start"), reference_rms,
                        a.margin, a.clip_weight)
        # A candidate keeps at least the starting profile's smallest phase margin in each case: the
        # paper scenario alone does not see a loop that lost its margin (held-out scenarios do).
        floors = (dict(zip(MARGIN_CASES, a.min_phase)) if a.min_phase
                  else margins_of(design, a.config, a.profile))
        print("start: score %.3f, mean lagged max %.2f cm; smallest phase margins %s" % (
            best[0], best[1], {k: round(v, 1) for k, v in floors.items()}), flush=True)
        for i in range(a.count):
            p, changes = candidate(best_profile, rng, a.spread)
            if not changes:
                continue
            path = os.path.join(a.out, "candidate.yaml")
            write_profiles(profiles, a.profile, p, path)
            have = margins_of(design, path, a.profile)
            if any(have[k] < floors[k] for k in floors):
                continue
            got = evaluate(pool, sim, path, a.profile, os.path.join(a.out, "run"), reference_rms,
                           a.margin, a.clip_weight)
            if got[:2] < best[:2]:
                best, best_profile = got, p
                print("%d: score %.3f, mean lagged max %.2f cm, %s" % (i, got[0], got[1], changes),
                      flush=True)
    write_profiles(profiles, a.profile, best_profile, os.path.join(a.out, "best.yaml"))
    print()
    print("best: score %.3f (0: every goal met); changed: %s" % (
        best[0], changed(start_profile, best_profile) or "none"))
    print(table(best[2], reference_rms))
    print("profiles file with it: %s" % os.path.join(a.out, "best.yaml"))


if __name__ == "__main__":
    main()

#!/usr/bin/python3
"""The two halves of tools/bench/soak.sh.

make:    the looped scenario (the paper's two goals, there at 5 + 60 k s and back at 35 + 60 k s,
         6 s each, its noise, no faults) and the deployment (the chosen one, its recorder keeping
         health and the plant's fault state only).
analyse: from DIR/processes.csv (RSS, threads, descriptors per process over time) and the
         recorder's CSVs of the run: DIR/soak.json, DIR/soak.png and a table. A process "grew"
         when, after the first 2 minutes (warm-up), its RSS rose by more than 2 MB and 2 %, or its
         threads or descriptors rose at all; the misses "grew" when the second half's per-minute
         mean (after the first 2 minutes) exceeds twice the first half's plus 10.
"""
import argparse
import csv
import json
import os
import sys

import yaml

WARMUP_S = 120.0


def make(args):
    with open(args.paper) as f:
        paper = yaml.safe_load(f)
    there, back = paper["goals"][0], paper["goals"][1]
    goals = []
    for k in range(args.minutes):
        for start, g in ((5 + 60 * k, there), (35 + 60 * k, back)):
            goals.append({"start_s": start, "duration_s": g["duration_s"],
                          "position": g["position"], "rotation": g["rotation"]})
    scenario = {
        "name": "soak",
        "description": f"The paper scenario's moves there and back every 60 s for "
                       f"{args.minutes} min, its noise, no faults (tools/bench/soak.sh).",
        "duration_s": 60 * args.minutes,
        "control_rate_hz": paper["control_rate_hz"],
        "seed": paper.get("seed", 1),
        "initial_zeta": paper["initial_zeta"],
        "noise": paper["noise"],
        "goals": goals,
    }
    with open(args.scenario_out, "w") as f:
        f.write("# Made by tools/bench/soak.py make; not shipped.\n")
        yaml.safe_dump(scenario, f, sort_keys=False)
    # The deployment file as it is, its name and its recorder's arguments changed in place (the
    # launcher reads a plain subset of YAML: deploy/deployments/README.md).
    with open(args.deployment) as f:
        lines = f.read().splitlines()
    keep = '--topics, "health,plant_fault_state", --no-sim-layout'
    out, in_recorder, done = [], False, False
    for line in lines:
        if line.startswith("name:"):
            line = "name: soak-" + line.split(":", 1)[1].split("#")[0].strip()
        if in_recorder and not line.startswith(" "):
            if not done:
                out.append(f"  args: [{keep}]")
                done = True
            in_recorder = False
        if in_recorder and line.strip().startswith("args:"):
            inner = line.split("[", 1)[1].rsplit("]", 1)[0].strip()
            line = f"  args: [{inner + ', ' if inner else ''}{keep}]"
            done = True
        if line.startswith("recorder:"):
            in_recorder = True
        out.append(line)
    if not done:
        out += (["recorder:"] if not any(x.startswith("recorder:") for x in lines) else [])
        out.append(f"  args: [{keep}]")
    with open(args.deployment_out, "w") as f:
        f.write("# Made by tools/bench/soak.py make from " + args.deployment + "; not shipped.\n")
        f.write("\n".join(out) + "\n")


def read_csv(path):
    if not os.path.exists(path):
        return []
    with open(path) as f:
        return list(csv.DictReader(f))


def column(rows, prefix):
    for key in (rows[0].keys() if rows else []):
        if key.split("[")[0] == prefix:
            return key
    return None


def per_minute(points, minutes):
    """points: (plant time s, cumulative count), any order: the count's rise in each minute."""
    out = [0] * minutes
    last = 0
    for t, n in sorted(points):
        m = min(int(t // 60), minutes - 1)
        if n > last:
            out[m] += n - last
        last = max(last, n)
    return out


def analyse(args):
    procs = {}
    t0 = None
    for r in read_csv(os.path.join(args.dir, "processes.csv")):
        t = float(r["wall_s"])
        t0 = t if t0 is None else min(t0, t)
        procs.setdefault(r["name"], []).append(
            (t, int(r["rss_kb"]), int(r["threads"]), int(r["fds"])))
    if not procs:
        print("soak.py: no process was sampled (see launch.log)", file=sys.stderr)
        return 1
    with open(os.path.join(args.dir, "soak-scenario.yaml")) as f:
        minutes = int(yaml.safe_load(f)["duration_s"] // 60)
    result = {"command": args.command, "run_exit": args.run_status, "minutes": minutes,
              "processes": {}, "grew": []}
    for name, rows in sorted(procs.items()):
        rows = [(t - t0, rss, th, fd) for t, rss, th, fd in rows]
        after = [r for r in rows if r[0] >= WARMUP_S] or rows
        first, last = after[0], after[-1]
        rss_rise_kb = last[1] - first[1]
        p = {"samples": len(rows), "rss_mb_start": first[1] / 1024, "rss_mb_end": last[1] / 1024,
             "rss_mb_max": max(r[1] for r in rows) / 1024,
             "threads_start": first[2], "threads_end": last[2], "threads_max": max(r[2] for r in after),
             "fds_start": first[3], "fds_end": last[3], "fds_max": max(r[3] for r in after)}
        result["processes"][name] = p
        if rss_rise_kb > 2048 and rss_rise_kb > 0.02 * first[1]:
            result["grew"].append(f"{name}: RSS {first[1] / 1024:.1f} -> {last[1] / 1024:.1f} MB")
        if last[2] > first[2]:
            result["grew"].append(f"{name}: threads {first[2]} -> {last[2]}")
        if last[3] > first[3]:
            result["grew"].append(f"{name}: descriptors {first[3]} -> {last[3]}")

    run = os.path.join(args.dir, "run")
    state = read_csv(os.path.join(run, "amsys_plant_fault_state.csv"))
    holds = [0] * minutes
    if state:
        ts, md = column(state, "stamp_ns"), column(state, "missed_deadlines")
        holds = per_minute([(int(r[ts]) * 1e-9, int(r[md])) for r in state], minutes)
    health = read_csv(os.path.join(run, "amsys_health.csv"))
    misses = {}
    if health:
        ts, md, sid = (column(health, "stamp_ns"), column(health, "missed_deadlines"),
                       column(health, "service_id"))
        names = ["plant", "estimator", "planner", "controller", "supervisor"]
        for s in range(5):
            pts = [(int(r[ts]) * 1e-9, int(r[md])) for r in health if int(r[sid]) == s]
            misses[names[s]] = per_minute(pts, minutes)
    result["plant_holds_per_minute"] = holds
    result["supervisor_missed_deadlines_per_minute"] = misses

    def halves(series):
        series = series[2:] if len(series) > 4 else series  # the first 2 minutes: warm-up
        h = len(series) // 2
        a, b = series[:h] or [0], series[h:] or [0]
        return sum(a) / len(a), sum(b) / len(b)

    for label, series in [("plant holds", holds)] + [(f"{k} misses", v) for k, v in misses.items()]:
        a, b = halves(series)
        if b > 2 * a + 10:
            result["grew"].append(f"{label} per minute: {a:.1f} in the first half, {b:.1f} in the second")
    with open(os.path.join(args.dir, "soak.json"), "w") as f:
        json.dump(result, f, indent=2)
    plot(args.dir, procs, t0, holds, misses)

    print(f"command: {args.command}")
    print(f"{minutes} min, run exit {args.run_status}")
    print("| process | RSS after warm-up (MB) | RSS at the end (MB) | threads | descriptors |")
    print("|---|---|---|---|---|")
    for name, p in result["processes"].items():
        print(f"| {name} | {p['rss_mb_start']:.1f} | {p['rss_mb_end']:.1f} | "
              f"{p['threads_start']} -> {p['threads_end']} | {p['fds_start']} -> {p['fds_end']} |")
    a, b = halves(holds)
    print(f"plant holds per minute: mean {a:.1f} in the first half, {b:.1f} in the second, "
          f"max {max(holds) if holds else 0}, total {sum(holds)}")
    for k, v in misses.items():
        if sum(v):
            a, b = halves(v)
            print(f"supervisor's missed deadlines of the {k} per minute: {a:.1f} then {b:.1f}, total {sum(v)}")
    print("grew: " + ("; ".join(result["grew"]) if result["grew"] else "nothing"))
    print(f"files: {os.path.join(args.dir, 'soak.json')}, {os.path.join(args.dir, 'soak.png')}")
    return 0 if args.run_status == 0 and not result["grew"] else 1


def plot(folder, procs, t0, holds, misses):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("soak.py: matplotlib missing, no soak.png", file=sys.stderr)
        return
    fig, ax = plt.subplots(3, 1, figsize=(9, 9), sharex=True)
    for name, rows in sorted(procs.items()):
        t = [(r[0] - t0) / 60 for r in rows]
        ax[0].plot(t, [r[1] / 1024 for r in rows], label=name)
        ax[1].plot(t, [r[2] for r in rows], label=name + " threads")
        ax[1].plot(t, [r[3] for r in rows], linestyle="--", label=name + " fds")
    ax[0].set_ylabel("RSS [MB]")
    ax[0].legend(fontsize=7, ncol=3)
    ax[1].set_ylabel("threads (solid), fds (dashed)")
    ax[1].legend(fontsize=6, ncol=3)
    minutes = [m + 0.5 for m in range(len(holds))]
    ax[2].bar(minutes, holds, width=0.4, label="plant holds")
    for k, v in misses.items():
        if sum(v):
            ax[2].plot(minutes, v, marker=".", label=f"supervisor: {k} misses")
    ax[2].set_ylabel("per minute")
    ax[2].set_xlabel("minutes (wall time for processes, plant time for counts)")
    ax[2].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "soak.png"), dpi=100)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    sub = ap.add_subparsers(dest="what", required=True)
    m = sub.add_parser("make")
    m.add_argument("--minutes", type=int, required=True)
    m.add_argument("--paper", required=True)
    m.add_argument("--deployment", required=True)
    m.add_argument("--scenario-out", required=True)
    m.add_argument("--deployment-out", required=True)
    a = sub.add_parser("analyse")
    a.add_argument("--dir", required=True)
    a.add_argument("--run-status", type=int, default=0)
    a.add_argument("--command", default="")
    args = ap.parse_args()
    if args.what == "make":
        make(args)
        return 0
    return analyse(args)


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/python3
"""amsys-matrix: runs amsys-sim over profile x {noise on, off} x {faults on, off} and writes the
table into docs/control.md between <!-- matrix:begin --> and <!-- matrix:end --> (nothing else in
that file is touched). Without the markers the table is printed only.
Exit 0 ok, 2 bad usage, 1 a run failed.
"""

import argparse
import concurrent.futures
import datetime
import json
import os
import platform
import subprocess
import sys

PROG = "amsys-matrix"
BEGIN = "<!-- matrix:begin -->"
END = "<!-- matrix:end -->"
HERE = os.path.dirname(os.path.abspath(__file__))


def repo_root():
    # build/bin/amsys-matrix -> repo; tools/report/matrix.py -> repo
    for up in (os.path.join(HERE, "..", ".."),):
        if os.path.exists(os.path.join(up, "deploy", "scenarios")):
            return os.path.abspath(up)
    return os.getcwd()


def run_one(sim, scenario, out, profile, noise, faults, seed, extra):
    cmd = [sim, "--scenario", scenario, "--out", out, "--profile", profile, "--seed", str(seed)]
    if not noise:
        cmd.append("--no-noise")
    if not faults:
        cmd.append("--no-faults")
    cmd += extra
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if p.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)}: exit {p.returncode}: {p.stderr.strip()}")
    with open(os.path.join(out, "metrics.json"), "r", encoding="utf-8") as f:
        return json.load(f)


def cm(v):
    return "—" if v is None else f"{v * 100:.2f}"


def row(profile, noise, faults, m):
    o = m["overall"]
    rec = [r["under_1cm_s"] for r in m["recovery"]]
    if not rec:
        worst = "—"
    elif any(r is None for r in rec):
        worst = f"{sum(r is None for r in rec)} of {len(rec)} not"
    else:
        worst = f"{max(rec):.2f}"
    div = f"yes, {m['diverged_at_s']:.2f} s" if m["diverged"] else "no"
    return (f"| {profile} | {'on' if noise else 'off'} | {'on' if faults else 'off'} | {div} | "
            f"{cm(o['ee_position_rms_m'])} | {cm(o['ee_position_max_m'])} | {worst} | "
            f"{m['limit_violation_steps']} | {m['clamps']['last_guard_fraction'] * 100:.3f} | "
            f"{m['clamps']['plant_steps']} | {m['real_time_factor']:.0f} |")


def main(argv):
    root = repo_root()
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n")[0])
    ap.add_argument("--sim", default=os.path.join(HERE, "amsys-sim"),
                    help="amsys-sim binary (default: beside this script)")
    ap.add_argument("--scenario", default=os.path.join(root, "deploy", "scenarios", "paper.yaml"))
    ap.add_argument("--profiles", default="paper,paper-stable,tuned")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out", default=os.path.join(root, "build", "matrix"),
                    help="folder for the runs (one subfolder each)")
    ap.add_argument("--doc", default=os.path.join(root, "docs", "control.md"))
    ap.add_argument("--jobs", type=int, default=1, help="runs in parallel")
    ap.add_argument("--print-only", action="store_true", help="do not touch the doc")
    try:
        args = ap.parse_args(argv)
    except SystemExit as e:
        return 0 if e.code == 0 else 2
    if not os.path.exists(args.sim):
        print(f"{PROG}: error: no amsys-sim at {args.sim} (build it, or pass --sim)", file=sys.stderr)
        return 2
    if not os.path.exists(args.scenario):
        print(f"{PROG}: error: no scenario {args.scenario}", file=sys.stderr)
        return 2
    combos = [(p, n, f) for p in args.profiles.split(",") for n in (True, False) for f in (True, False)]
    jobs = {}
    with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        for p, n, f in combos:
            out = os.path.join(args.out, f"{p}-noise{'on' if n else 'off'}-faults{'on' if f else 'off'}")
            jobs[(p, n, f)] = pool.submit(run_one, args.sim, args.scenario, out, p, n, f, args.seed, [])
        results = {}
        try:
            for k, fut in jobs.items():
                results[k] = fut.result()
        except RuntimeError as e:
            print(f"{PROG}: error: {e}", file=sys.stderr)
            return 1
    scen = os.path.relpath(args.scenario, root)
    lines = [
        f"Scenario `{scen}`, seed {args.seed}; `tools/report/matrix.py` "
        f"({datetime.date.today().isoformat()}, {platform.node() or 'host'}, "
        f"{os.cpu_count()} cores). Faults off keeps the payload events. "
        "Recovery: worst time after an event until the 0.5 s moving RMS of the end-effector error "
        "stays under 1 cm.",
        "",
        "| profile | noise | faults | diverged | EE RMS [cm] | EE max [cm] | worst recovery < 1 cm [s] "
        "| limit violations | last-guard clips [%] | plant clips | real-time factor |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    lines += [row(p, n, f, results[(p, n, f)]) for p, n, f in combos]
    table = "\n".join(lines)
    print(table)
    if args.print_only:
        return 0
    if not os.path.exists(args.doc):
        print(f"{PROG}: {args.doc} does not exist: table printed only", file=sys.stderr)
        return 0
    with open(args.doc, "r", encoding="utf-8") as f:
        text = f.read()
    b, e = text.find(BEGIN), text.find(END)
    if b < 0 or e < b:
        print(f"{PROG}: {args.doc} has no {BEGIN} ... {END} markers: table printed only",
              file=sys.stderr)
        return 0
    text = text[: b + len(BEGIN)] + "\n" + table + "\n" + text[e:]
    with open(args.doc, "w", encoding="utf-8") as f:
        f.write(text)
    print(f"{PROG}: table written to {args.doc}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

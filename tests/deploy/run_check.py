#!/usr/bin/env python3
"""Judges a run folder of deploy/launch.sh for the deploy tests, and prints its figures.

  run_check.py realtime RUN [--max-miss-fraction F]
  run_check.py cut RUN HEALTH_LOG --links BENCH_LOG [--cuts N] [--grace-ms G]
  run_check.py loss RUN --from-mono A --to-mono B
  run_check.py metrics SIM_METRICS RUN_METRICS

realtime: misses (the plant's missed command deadlines, and the supervisor's per service) under
the fraction of periods; every service reported ok and never lost afterwards; no limit violation.
cut: for each link cut (a gap of 100 ms or more in the commands the vehicle received, matched
with the cut's "link down at T, up at T" line of deploy/bench.sh in BENCH_LOG): the plant holds
within 5 periods of the last command, starts the safe descent after its grace time; the commands
are back within 100 ms of the link, and the plant back to normal by itself within 50 ms of them;
the supervisor (HEALTH_LOG: its health samples as seen on the ground host, each line
"MONOTONIC_S JSON") reports the plant lost within 0.5 s, by name; no limit violation; the end
effector back within 1 cm (0.5 s moving RMS), and how long that took.
loss: no safe descent, the loop continued; misses and EE RMS.
metrics: amsys-sim's metrics.json against a run's, bit for bit but for the run's own entries.
Exit 0 when every check holds, 1 otherwise; one "ok:" or "FAIL:" line per check.
"""

import argparse
import bisect
import csv
import json
import math
import os
import re
import sys

FAILS = []


def check(ok, what):
    print(("ok: " if ok else "FAIL: ") + what)
    if not ok:
        FAILS.append(what)


def rows(path):
    with open(path, newline="") as f:
        r = csv.reader(f)
        header = [h.split("[")[0] for h in next(r)]
        for row in r:
            if len(row) == len(header):
                yield dict(zip(header, row))


def fault_states(run):
    out = []
    for r in rows(os.path.join(run, "amsys_plant_fault_state.csv")):
        out.append({"recv": int(r["recv_ns"]) * 1e-9, "stamp": int(r["stamp_ns"]) * 1e-9,
                    "failsafe": int(r["failsafe"]), "missed": int(r["missed_deadlines"])})
    out.sort(key=lambda x: x["recv"])
    return out


def commands(run):
    out = [(int(r["recv_ns"]) * 1e-9, int(r["stamp_ns"]) * 1e-9)
           for r in rows(os.path.join(run, "amsys_actuator_command.csv"))]
    out.sort()
    return out


def wall_to_mono(run):
    """Wall-clock seconds -> the recorder's monotonic seconds, near a time: each command carries
    its wall-clock send time and its monotonic receive time (one machine, two clocks), so
    send - receive is the clocks' offset less the command's latency; the largest such value
    within 2 s of a time (the offset can slew) is the offset to within the fastest delivery."""
    pairs = sorted((int(r["recv_ns"]) * 1e-9, int(r["send_ns"]) * 1e-9)
                   for r in rows(os.path.join(run, "amsys_actuator_command.csv")))
    recv = [x[0] for x in pairs]

    def convert(wall):
        offset = max(w - m for m, w in pairs)  # a first guess, to find the window
        lo = bisect.bisect_left(recv, wall - offset - 2.0)
        hi = bisect.bisect_right(recv, wall - offset + 2.0)
        if hi > lo:
            offset = max(w - m for m, w in pairs[lo:hi])
        return wall - offset
    return convert


def bench_links(path):
    """[(down, up)] wall-clock seconds from deploy/bench.sh's cut lines in a log."""
    with open(path) as f:
        return [(float(d), float(u)) for d, u in
                re.findall(r"link down at ([0-9.]+), up at ([0-9.]+)", f.read())]


def ee_error(run):
    t, e = [], []
    for r in rows(os.path.join(run, "reference.csv")):
        t.append(float(r["t"]))
        e.append(float(r["ee_err"]))
    return t, e


def moving_rms(t, e, window=0.5):
    """[(t_i, RMS of e over (t_i - window, t_i])] by a running sum."""
    out, s, j = [], 0.0, 0
    for i in range(len(t)):
        s += e[i] * e[i]
        while t[j] <= t[i] - window:
            s -= e[j] * e[j]
            j += 1
        out.append((t[i], math.sqrt(max(s, 0.0) / (i - j + 1))))
    return out


def metrics(run):
    with open(os.path.join(run, "metrics.json")) as f:
        return json.load(f)


def health_log(path):
    """[(monotonic s, sample)] of the ground host's view of amsys/health."""
    out = []
    with open(path) as f:
        for line in f:
            stamp, _, text = line.partition(" ")
            try:
                out.append((float(stamp), json.loads(text)))
            except ValueError:
                continue
    return out


NAMES = {0: "plant", 1: "estimator", 2: "planner", 3: "controller", 4: "supervisor"}
STATES = {0: "ok", 1: "degraded", 2: "lost"}


def cmd_realtime(a):
    m = metrics(a.run)
    fs = fault_states(a.run)
    periods = m["overall"]["samples"]
    plant_missed = fs[-1]["missed"] if fs else -1
    health = list(rows(os.path.join(a.run, "amsys_health.csv")))
    sup_missed = {}
    first_ok, lost_after = {}, {}
    for h in health:
        sid, state = int(h["service_id"]), int(h["state"])
        sup_missed[sid] = max(sup_missed.get(sid, 0), int(h["missed_deadlines"]))
        if state == 0 and sid not in first_ok:
            first_ok[sid] = int(h["seq"])
        if state == 2 and sid in first_ok:
            lost_after[sid] = lost_after.get(sid, 0) + 1
    limit = a.max_miss_fraction * periods
    print(f"figures: periods {periods}, plant missed {plant_missed}, supervisor missed "
          + ", ".join(f"{NAMES[k]} {v}" for k, v in sorted(sup_missed.items()))
          + f", EE RMS {m['overall']['ee_position_rms_m'] * 1e3:.2f} mm, "
          f"limit violations {m['limit_violation_steps']}")
    check(periods > 1000, f"the run recorded {periods} periods")
    check(0 <= plant_missed < limit, f"plant missed {plant_missed} command deadlines < {limit:.0f}")
    # The supervisor's counts are its view from outside the loop (a sample late there was in time
    # for the loop): twice the plant's bound, as in the one-host realtime test (docs/reliability.md,
    # "The whole suite, again and under a CPU hog").
    sup_limit = 2 * limit
    for sid in (0, 1, 3):
        check(sup_missed.get(sid, 0) < sup_limit,
              f"supervisor: {NAMES[sid]} missed {sup_missed.get(sid, 0)} < {sup_limit:.0f}")
    for sid in range(5):
        check(sid in first_ok, f"{NAMES[sid]} reported ok")
        check(lost_after.get(sid, 0) == 0,
              f"{NAMES[sid]} never lost after ok ({lost_after.get(sid, 0)} lost samples)")
    # A late command may make the plant hold for a period (counted among the misses above); a
    # healthy link never lets it reach the safe descent.
    holds = sum(1 for a, b in zip(fs, fs[1:]) if a["failsafe"] == 0 and b["failsafe"] == 1)
    check(all(s["failsafe"] != 2 for s in fs),
          f"the plant never started the safe descent ({holds} short holds)")
    check(m["limit_violation_steps"] == 0, "no limit violation")


def cut_intervals(cmds, min_gap=0.1):
    """[(last command recv before the gap, first after, its plant stamp)] for gaps >= min_gap."""
    out = []
    for (r0, _), (r1, s1) in zip(cmds, cmds[1:]):
        if r1 - r0 >= min_gap:
            out.append((r0, r1, s1))
    return out


def cmd_cut(a):
    m = metrics(a.run)
    fs = fault_states(a.run)
    cmds = commands(a.run)
    health = health_log(a.health)
    t, e = ee_error(a.run)
    mrms = moving_rms(t, e)
    mrms_t = [x[0] for x in mrms]
    period = m["period_s"]
    cuts = cut_intervals(cmds)
    check(len(cuts) == a.cuts, f"{len(cuts)} command gaps of 100 ms or more (link cuts), "
          f"expected {a.cuts}")
    links = bench_links(a.links)
    check(len(links) == a.cuts, f"{len(links)} cuts in {a.links}, expected {a.cuts}")
    mono = wall_to_mono(a.run)
    table = []
    for k, (down, up, up_stamp) in enumerate(cuts):
        name = f"cut {k + 1}"
        if k >= len(links):
            break
        link_down, link_up = (mono(x) for x in links[k])
        link_ms = (link_up - link_down) * 1e3
        # The gap is this cut's: the link went down after the last command before it (give or
        # take the recorder's own delay in reading it) and came back before the first after.
        check(down - 0.05 <= link_down <= up and link_down <= link_up <= up + 1.0,
              f"{name}: the command gap ({down:.3f}-{up:.3f} s) spans the link's cut "
              f"({link_down:.3f}-{link_up:.3f} s, monotonic)")
        commands_ms = (up - link_up) * 1e3
        check(commands_ms < 100, f"{name}: commands back {commands_ms:.1f} ms after the link "
              f"returned (< 100 ms; the link was down {link_ms:.0f} ms)")
        after = [s for s in fs if s["recv"] > down]
        hold = next((s for s in after if s["failsafe"] >= 1), None)
        descent = next((s for s in after if s["failsafe"] == 2), None)
        back = next((s for s in after if s["failsafe"] == 0 and descent and s["recv"] > descent["recv"]),
                    None)
        check(hold is not None, f"{name}: the plant holds")
        check(descent is not None, f"{name}: the plant starts the safe descent")
        check(back is not None, f"{name}: the plant is back to normal")
        if not (hold and descent and back):
            continue
        hold_ms = (hold["recv"] - down) * 1e3
        descent_ms = (descent["recv"] - hold["recv"]) * 1e3
        resume_ms = (back["recv"] - up) * 1e3
        check(hold_ms <= 5 * period * 1e3 + 1.0,
              f"{name}: hold {hold_ms:.1f} ms after the last command (<= 5 periods + 1 ms)")
        check(a.grace_ms - 2 <= descent_ms <= a.grace_ms + 10,
              f"{name}: safe descent {descent_ms:.1f} ms after the hold (grace {a.grace_ms:.0f} ms)")
        check(back["recv"] >= up - 0.005, f"{name}: normal again only once commands are back")
        check(resume_ms < 50, f"{name}: normal {resume_ms:.0f} ms after the commands came back "
              f"(< 50 ms)")
        # The supervisor on the ground: the plant reported not ok, by name, within 0.5 s.
        first = next(((ts, h) for ts, h in health if ts > down and h.get("service_id") == 0
                      and h.get("state", 0) != 0), None)
        lost = next(((ts, h) for ts, h in health if ts > down and h.get("service_id") == 0
                     and h.get("state", 0) == 2), None)
        report_ms = (lost[0] - down) * 1e3 if lost else float("nan")
        if first:
            print(f"  {name}: first not-ok report of the plant {(first[0] - down) * 1e3:.0f} ms "
                  f"after the cut: {STATES.get(first[1]['state'])} ({first[1].get('last_error')})")
        check(lost is not None and report_ms < 500,
              f"{name}: supervisor reports plant lost ({lost[1].get('last_error', '') if lost else ''}) "
              f"{report_ms:.0f} ms after the cut")
        also = sorted({NAMES[h["service_id"]] for ts, h in health
                       if down < ts < up + 0.3 and h.get("state", 0) != 0})
        heard = next((h for ts, h in health if ts > up and h.get("service_id") == 0), None)
        print(f"  {name}: not ok on the ground during the cut: {', '.join(also)}; "
              f"first plant report after: {heard}")
        # The end effector: 0.5 s moving RMS of the EE error back under 1 cm after the link.
        i = bisect.bisect_left(mrms_t, up_stamp)
        # The peak from the cut to 3 s after the link returned (reference.csv may be decimated).
        peak = max((x[1] for x in mrms[bisect.bisect_left(mrms_t, up_stamp - (up - down)):
                                       bisect.bisect_left(mrms_t, up_stamp + 3.0)]),
                   default=float("nan"))
        j = i
        while j < len(mrms) and mrms[j][1] >= 0.01:
            j += 1
        settle_s = mrms[j][0] - up_stamp if j < len(mrms) else float("inf")
        check(j < len(mrms), f"{name}: EE 0.5 s moving RMS under 1 cm {settle_s:.2f} s after the "
              f"commands came back (peak {peak * 1e3:.1f} mm)")
        table.append((name, link_ms, up - down, commands_ms, hold_ms, descent_ms, report_ms,
                      resume_ms, peak, settle_s))
    check(m["limit_violation_steps"] == 0,
          f"no limit violation ({m['limit_violation_steps']} steps)")
    print("table: cut | link down ms | command gap ms | commands after link ms | hold after ms | "
          "descent after hold ms | supervisor report ms | normal after commands ms | "
          "peak EE moving RMS mm | back under 1 cm s")
    for n, link, gap, cmd, h, d, rep, res, peak, settle in table:
        print(f"table: {n} | {link:.0f} | {gap * 1e3:.0f} | {cmd:.1f} | {h:.1f} | {d:.1f} | "
              f"{rep:.0f} | {res:.0f} | {peak * 1e3:.1f} | {settle:.2f}")
    print(f"figures: EE RMS overall {m['overall']['ee_position_rms_m'] * 1e3:.2f} mm")


def cmd_loss(a):
    m = metrics(a.run)
    fs = fault_states(a.run)
    cmds = commands(a.run)
    # The loss window (CLOCK_MONOTONIC, as the recorder's recv_ns) in plant time, from the
    # commands received around its ends.
    recvs = [r for r, _ in cmds]
    a.from_s = cmds[min(bisect.bisect_left(recvs, a.from_mono), len(cmds) - 1)][1]
    a.to_s = cmds[max(bisect.bisect_left(recvs, a.to_mono) - 1, 0)][1]
    print(f"loss window: plant time {a.from_s:.3f} to {a.to_s:.3f} s")
    t, e = ee_error(a.run)
    sel = [x for tt, x in zip(t, e) if a.from_s <= tt <= a.to_s]
    rms = math.sqrt(sum(x * x for x in sel) / len(sel)) if sel else float("nan")
    cmd_in = [s for _, s in cmds if a.from_s <= s <= a.to_s]
    expected = (a.to_s - a.from_s) / m["period_s"]
    window = [s for s in fs if a.from_s <= s["stamp"] <= a.to_s + 0.2]
    missed = (window[-1]["missed"] - window[0]["missed"]) if len(window) >= 2 else -1
    holds = sum(1 for p, s in zip(fs, fs[1:]) if p["failsafe"] == 0 and s["failsafe"] == 1)
    print(f"figures: commands received {len(cmd_in)} of {expected:.0f} periods "
          f"({100 * (1 - len(cmd_in) / expected):.1f} % lost), plant missed deadlines in the "
          f"window {missed}, holds {holds}, EE RMS in the window {rms * 1e3:.2f} mm, overall "
          f"{m['overall']['ee_position_rms_m'] * 1e3:.2f} mm")
    check(all(s["failsafe"] != 2 for s in fs), "no safe descent")
    check(len(cmd_in) > 0.5 * expected, "the loop continued (most commands arrived)")
    check(rms < 0.01, f"EE RMS in the window {rms * 1e3:.2f} mm < 10 mm")
    check(m["limit_violation_steps"] == 0, "no limit violation")


def cmd_metrics(a):
    with open(a.sim) as f:
        sim = json.load(f)
    with open(a.rec) as f:
        rec = json.load(f)
    diffs = []

    def cmp(x, y, path):
        if isinstance(x, dict):
            for k, v in x.items():
                if not path and k in ("run", "real_time_factor", "wall_time_s"):
                    continue
                if not isinstance(y, dict) or k not in y:
                    diffs.append(f"{path}/{k}: missing")
                else:
                    cmp(v, y[k], f"{path}/{k}")
        elif isinstance(x, list):
            if not isinstance(y, list) or len(x) != len(y):
                diffs.append(f"{path}: lengths differ")
            else:
                for i, (u, v) in enumerate(zip(x, y)):
                    cmp(u, v, f"{path}/{i}")
        elif x != y:
            diffs.append(f"{path}: {x!r} vs {y!r}")

    cmp(sim, rec, "")
    print(f"figures: EE RMS {rec['overall']['ee_position_rms_m']!r} m (amsys-sim "
          f"{sim['overall']['ee_position_rms_m']!r} m), {len(diffs)} values differ")
    check(not diffs, "metrics bit-identical to amsys-sim's" + (f"; first: {diffs[0]}" if diffs else ""))


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("realtime")
    r.add_argument("run")
    r.add_argument("--max-miss-fraction", type=float, default=0.005)
    c = sub.add_parser("cut")
    c.add_argument("run")
    c.add_argument("health")
    c.add_argument("--links", required=True, help="deploy/bench.sh's output of the cuts")
    c.add_argument("--cuts", type=int, default=2)
    c.add_argument("--grace-ms", type=float, default=20.0)
    lo = sub.add_parser("loss")
    lo.add_argument("run")
    lo.add_argument("--from-mono", type=float, required=True)
    lo.add_argument("--to-mono", type=float, required=True)
    mm = sub.add_parser("metrics")
    mm.add_argument("sim")
    mm.add_argument("rec")
    a = p.parse_args()
    {"realtime": cmd_realtime, "cut": cmd_cut, "loss": cmd_loss, "metrics": cmd_metrics}[a.cmd](a)
    return 1 if FAILS else 0


if __name__ == "__main__":
    sys.exit(main())

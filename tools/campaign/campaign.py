#!/usr/bin/env python3
"""amsys reliability campaign: a scenario on a deployment, one fault of one process per run.

  tools/campaign/campaign.py --scenario FILE [--deployment FILE] [--targets a,b,...]
                             [--actions a,b,...] [--at S] [--stop-for S] [--restart-after S]
                             [--cut-ms MS] [--loss P] [--loss-for S]
                             [--out DIR] [--domain N] [--bin DIR] [--table FILE] [--dry-run]

For every target (a service of the deployment, or `record`, the recorder) and every action of the
table ACTIONS below, it runs the scenario with deploy/launch.sh --keep-going into
OUT/<target>-<action>/, does the action to that process when plant time reaches --at, ends the
run when plant time reaches the scenario's duration, and reads the run folder afterwards
(per-topic CSVs, the amsys-sim layout, logs). One row per run, written as a Markdown table to
--table (default OUT/campaign.md) and as JSON lines to OUT/campaign.jsonl:

  detection   the supervisor's first Health of the target that is not ok, after the action [s]
  failsafe    the plant's failsafe states after the action, with their plant times [s after]
  resume      plant time from the action to the plant's failsafe back to normal [s]
  peak EE     worst end-effector error from the action to the end of the window [mm]
  back <1 cm  time from the action until the error stays below 1 cm for 1 s [s]
  limits      commands outside the actuator limits (Table 1) / plant clips, after the action
  lost        truth samples the recorder did not get (seq gaps), over the whole run
  exits       exit statuses of the processes, the restarted one last

An action is one entry of ACTIONS: a name, what it does (a function of the run and the target's
pid) and a line of help. The target `link` is the link of the two-host bench the deployment's
hosts are on (netns:NAME-vehicle and netns:NAME-ground of deploy/bench.sh --name NAME, which must
be up); its actions are the network faults `cut` and `loss` (deploy/bench.sh cut, loss and
restore), the others' are the process actions. Exit 0 when every run was made, 1 when one could
not be, 2 on usage.
"""

import argparse
import csv
import json
import math
import os
import shlex
import signal
import subprocess
import sys
import time

PROG = "campaign.py"
ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "deploy"))
import deployment  # noqa: E402  (deploy/deployment.py: the launcher's own reader of the file)

CENTIMETRE = 0.01


class UsageError(Exception):
    pass


# --- the processes of a run --------------------------------------------------------------------


def children_of(root_pid):
    """Every descendant pid of root_pid, from /proc."""
    parents = {}
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            with open(f"/proc/{d}/stat") as f:
                stat = f.read()
            parents[int(d)] = int(stat[stat.rindex(")") + 2:].split()[1])
        except (OSError, ValueError, IndexError):
            continue
    out, todo = [], [root_pid]
    while todo:
        p = todo.pop()
        for c, pp in parents.items():
            if pp == p:
                out.append(c)
                todo.append(c)
    return out


def argv_of(pid):
    try:
        with open(f"/proc/{pid}/cmdline", "rb") as f:
            return [a.decode() for a in f.read().split(b"\0") if a]
    except OSError:
        return []


def find_process(launcher_pid, executable):
    """The pid of the process the launcher started for `executable` (its argv[0])."""
    for pid in children_of(launcher_pid):
        argv = argv_of(pid)
        if argv and os.path.basename(argv[0]) == executable:
            return pid
    return None


class PlantClock:
    """Plant time, live, from amsys/plant_fault_state (10 Hz and on change), heard where the
    recorder runs (its namespace and DDS interface, and the static peers of a unicast
    deployment)."""

    def __init__(self, bin_dir, dep, domain):
        rec = dep["recorder"]
        cmd = [os.path.join(bin_dir, "amsys-topic"), "echo", "plant_fault_state", "--json",
               "--dds", rec["dds"], "--domain", str(domain), "--log-level", "warn"]
        if rec.get("address"):
            cmd += ["--dds-interface", rec["address"]]
        if dep.get("discovery") == "unicast":
            cmd += ["--dds-peers", ";".join(dep["peers"])]
        if rec.get("kind") == "netns":
            cmd = ["ip", "netns", "exec", rec["ns"]] + cmd
        self.proc = subprocess.Popen(
            cmd, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, stdin=subprocess.DEVNULL)
        self.fd = self.proc.stdout.fileno()
        os.set_blocking(self.fd, False)
        self.t_s = -1.0
        self.buf = ""

    def now(self):
        try:
            chunk = os.read(self.fd, 1 << 16).decode(errors="replace")
        except (BlockingIOError, OSError):
            chunk = ""
        if chunk:
            self.buf += chunk
            *lines, self.buf = self.buf.split("\n")
            for line in lines:
                try:
                    self.t_s = max(self.t_s, json.loads(line)["stamp_ns"] * 1e-9)
                except (ValueError, KeyError):
                    pass
        return self.t_s

    def stop(self):
        self.proc.terminate()
        try:
            self.proc.wait(5)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()


class Run:
    """One launcher run, with what the campaign did in it."""

    def __init__(self, args, target, executable, out):
        self.args, self.target, self.executable, self.out = args, target, executable, out
        self.launcher = None
        self.restarted = None  # the process the campaign started again
        self.events = []       # (what, monotonic ns, plant time s)
        self.restart_status = None

    def note(self, what, plant_s):
        self.events.append({"what": what, "mono_ns": time.monotonic_ns(), "plant_s": plant_s})

    def pid(self):
        return find_process(self.launcher.pid, self.executable)

    def restart(self, clock):
        """The target's command again, as the launcher started it (logs/NAME.cmd)."""
        name = "record" if self.target == "record" else self.target
        with open(os.path.join(self.out, "logs", f"{name}.cmd")) as f:
            cmd = shlex.split(f.read())
        if self.target == "record":  # a new recording beside the first, not over it
            i = cmd.index("--out")
            cmd[i + 1] = os.path.join(self.out, "record-restart")
        log = open(os.path.join(self.out, "logs", f"{name}-restart.log"), "w")
        self.restarted = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT,
                                          stdin=subprocess.DEVNULL, start_new_session=True)
        self.note("restarted", clock.now())

    def stop_restarted(self):
        if self.restarted is None or self.restarted.poll() is not None:
            if self.restarted is not None:
                self.restart_status = self.restarted.returncode
            return
        self.restarted.send_signal(signal.SIGTERM)
        try:
            self.restart_status = self.restarted.wait(5)
        except subprocess.TimeoutExpired:
            self.restarted.kill()
            self.restart_status = self.restarted.wait()


# --- the actions: one entry each ---------------------------------------------------------------


def act_signal(sig):
    def act(run, pid, clock):
        os.kill(pid, sig)
        run.note(signal.Signals(sig).name, clock.now())
    return act


def act_stop(run, pid, clock):
    os.kill(pid, signal.SIGSTOP)
    run.note("SIGSTOP", clock.now())
    time.sleep(run.args.stop_for)
    os.kill(pid, signal.SIGCONT)
    run.note("SIGCONT", clock.now())


def act_restart(run, pid, clock):
    os.kill(pid, signal.SIGKILL)
    run.note("SIGKILL", clock.now())
    time.sleep(run.args.restart_after)
    run.restart(clock)


BENCH = os.path.join(ROOT, "deploy", "bench.sh")


def bench(run, *words):
    """deploy/bench.sh --name NAME WORDS...; its output into the run's logs/bench.log."""
    r = subprocess.run([BENCH, "--name", run.bench, *words], capture_output=True, text=True,
                       timeout=120)
    with open(os.path.join(run.out, "logs", "bench.log"), "a") as f:
        f.write(r.stdout + r.stderr)
    if r.returncode != 0:
        raise RuntimeError(f"bench.sh {' '.join(words)}: exit {r.returncode}: "
                           f"{(r.stderr or r.stdout).strip()}")
    return r.stdout.strip()


def act_cut(run, pid, clock):
    run.note(f"link cut {run.args.cut_ms:.0f} ms", clock.now())
    line = bench(run, "cut", str(int(run.args.cut_ms)))
    run.note(f"link back: {line.split(': ', 1)[-1]}", clock.now())


def act_loss(run, pid, clock):
    run.note(f"loss {run.args.loss} % both ways", clock.now())
    try:
        bench(run, "loss", str(run.args.loss), "both")
        time.sleep(run.args.loss_for)
    finally:
        bench(run, "restore")
    run.note("loss removed", clock.now())


ACTIONS = {
    "sigkill": (act_signal(signal.SIGKILL), "SIGKILL"),
    "sigterm": (act_signal(signal.SIGTERM), "SIGTERM (a clean stop)"),
    "sigstop": (act_stop, "SIGSTOP, SIGCONT after --stop-for seconds"),
    "restart": (act_restart, "SIGKILL, then the same command again after --restart-after seconds"),
    "cut": (act_cut, "target link: the bench's link down for --cut-ms (deploy/bench.sh cut)"),
    "loss": (act_loss, "target link: --loss percent lost both ways for --loss-for seconds"),
}
NETWORK_ACTIONS = {"cut", "loss"}
LINK = "link"


def bench_of(dep, path):
    """NAME of the bench whose namespaces NAME-vehicle and NAME-ground the deployment uses."""
    hosts = {h.get("ns", "") for h in [dep["recorder"], *dep["services"]] if h.get("ns")}
    names = {ns[:-len("-vehicle")] for ns in hosts if ns.endswith("-vehicle")}
    for name in names:
        if f"{name}-ground" in hosts:
            return name
    raise UsageError(f"--targets link: {path} has no hosts netns:NAME-vehicle and "
                     "netns:NAME-ground (a bench of deploy/bench.sh)")


# --- reading a run folder ----------------------------------------------------------------------


def read_csv(path):
    try:
        with open(path, newline="") as f:
            r = csv.reader(f)
            header = next(r)
            rows = [row for row in r if len(row) == len(header)]
    except (OSError, StopIteration):
        return [], {}
    return rows, {name: i for i, name in enumerate(header)}


def evaluate(run, service_ids, window_s):
    out = run.out
    act = run.events[0] if run.events else None
    row = {"target": run.target, "action": run.action, "at_plant_s": act["plant_s"] if act else None}
    if act is None:
        row["error"] = "the action was not made"
        return row
    t_act, mono_act = act["plant_s"], act["mono_ns"]

    # Detection by the supervisor (Health of the target, not ok; of the plant for the link).
    sid = service_ids.get("plant" if run.target == LINK else run.target)
    rows, c = read_csv(os.path.join(out, "amsys_health.csv"))
    row["detection_s"] = None
    if sid is not None and c:
        for r in rows:
            if int(r[c["service_id[-]"]]) == sid and int(r[c["recv_ns[ns]"]]) > mono_act and \
                    int(r[c["state[-]"]]) != 0:
                row["detection_s"] = (int(r[c["recv_ns[ns]"]]) - mono_act) * 1e-9
                row["detection_state"] = {1: "degraded", 2: "lost"}.get(int(r[c["state[-]"]]))
                break

    # The plant's failsafe after the action.
    rows, c = read_csv(os.path.join(out, "amsys_plant_fault_state.csv"))
    seq, last, resume, clips0, clips1 = [], None, None, None, None
    for r in rows:
        t = int(r[c["stamp_ns[ns]"]]) * 1e-9
        if int(r[c["recv_ns[ns]"]]) < mono_act:
            last = int(r[c["failsafe[-]"]])
            clips0 = int(r[c["clip_count[-]"]])
            continue
        fs = int(r[c["failsafe[-]"]])
        clips1 = int(r[c["clip_count[-]"]])
        if fs != last:
            seq.append((fs, t - t_act))
            if fs == 0 and resume is None and seq[:-1]:
                resume = t - t_act
            last = fs
    row["failsafe"] = seq
    row["resume_s"] = resume
    row["plant_clips"] = (clips1 - clips0) if clips0 is not None and clips1 is not None else None

    # End-effector error (the amsys-sim layout's reference.csv) after the action.
    rows, c = read_csv(os.path.join(out, "reference.csv"))
    peak, back, above_t = 0.0, None, None
    samples = [(float(r[c["t[s]"]]), float(r[c["ee_err[m]"]])) for r in rows] if c else []
    window = [(t, e) for t, e in samples if t_act <= t < t_act + window_s and math.isfinite(e)]
    for t, e in window:
        peak = max(peak, e)
    start = t_act
    for t, e in window:
        if e >= CENTIMETRE:
            start = None
        elif start is None:
            start = t
        if start is not None and t - start >= 1.0:
            back = start - t_act
            break
    row["peak_ee_mm"] = 1e3 * peak if window else None
    row["back_within_1cm_s"] = back

    # Commands outside the limits (Table 1), after the action.
    rows, c = read_csv(os.path.join(out, "amsys_actuator_command.csv"))
    lo, hi = [0, 0, 0, 0, -0.7, -0.4], [8, 8, 8, 8, 0.7, 0.4]
    outside = 0
    for r in rows:
        if int(r[c["recv_ns[ns]"]]) < mono_act:
            continue
        u = [float(r[c[f"u[{j}][N|N*m]"]]) for j in range(6)]
        outside += any(not (lo[j] <= u[j] <= hi[j]) for j in range(6))
    row["commands_outside_limits"] = outside

    # Truth samples the recorder did not get: seq gaps (a restarted plant starts again at 0).
    rows, c = read_csv(os.path.join(out, "amsys_truth.csv"))
    lost, prev = 0, None
    for r in rows:
        s = int(r[c["seq[-]"]])
        if prev is not None and s > prev + 1:
            lost += s - prev - 1
        prev = s
    row["truth_rows"] = len(rows)
    row["truth_lost"] = lost

    # Exit statuses: the launcher names every process that did not exit 0.
    statuses = {}
    try:
        with open(os.path.join(out, "logs", "launch.log")) as f:
            for line in f:
                if ": exit status " in line and line.startswith("launch.sh: "):
                    name, rest = line[len("launch.sh: "):].split(": exit status ", 1)
                    statuses[name] = rest.split(";")[0].strip()
    except OSError:
        pass
    row["exit_statuses"] = statuses
    row["restarted_exit"] = run.restart_status
    row["launcher_exit"] = run.launcher.returncode
    row["events"] = run.events
    row["window_s"] = window_s
    return row


# --- one run ----------------------------------------------------------------------------------


def on_term(signum, frame):
    raise KeyboardInterrupt  # SIGTERM as Ctrl-C: the run in progress is stopped cleanly



def one_run(args, dep, target, action, domain):
    out = os.path.join(args.out, f"{target}-{action}")
    os.makedirs(os.path.join(out, "logs"), exist_ok=True)
    executable = "" if target == LINK else "amsys-record" if target == "record" else \
        os.path.basename(next(s for s in dep["services"] if s["name"] == target)["executable"])
    run = Run(args, target, executable, out)
    run.action = action
    run.bench = args.bench
    cmd = [os.path.join(ROOT, "deploy", "launch.sh"), "--deployment", args.deployment,
           "--scenario", args.scenario, "--out", out, "--domain", str(domain), "--bin", args.bin,
           "--keep-going", "--grace", "3"]
    log = open(os.path.join(out, "logs", "launch.log"), "w")
    run.launcher = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT,
                                    stdin=subprocess.DEVNULL, start_new_session=True)
    clock = PlantClock(args.bin, dep, domain)
    duration = scenario_duration(args.scenario)
    deadline = time.monotonic() + 3 * duration + 60
    try:
        while clock.now() < args.at and run.launcher.poll() is None:
            if time.monotonic() > deadline:
                raise RuntimeError("plant time never reached --at")
            time.sleep(0.005)
        pid = None if target == LINK else run.pid()
        if pid is None and target != LINK:
            raise RuntimeError(f"no {executable} process under the launcher")
        ACTIONS[action][0](run, pid, clock)
        while clock.now() < duration and run.launcher.poll() is None and \
                time.monotonic() < deadline:
            time.sleep(0.05)
    except RuntimeError as e:
        print(f"{PROG}: {target} {action}: {e}", file=sys.stderr)
    finally:
        signal.signal(signal.SIGTERM, signal.SIG_IGN)  # finish stopping this run first
        time.sleep(0.5)
        run.stop_restarted()
        if run.launcher.poll() is None:
            run.launcher.send_signal(signal.SIGINT)  # the launcher stops, records and reports
        try:
            run.launcher.wait(120)
        except subprocess.TimeoutExpired:
            os.killpg(run.launcher.pid, signal.SIGKILL)
            run.launcher.wait()
        clock.stop()
        signal.signal(signal.SIGTERM, on_term)
    return evaluate(run, deployment.SERVICE_IDS, args.window)


def scenario_duration(path):
    with open(path) as f:
        for line in f:
            if line.startswith("duration_s:"):
                return float(line.split(":", 1)[1].split("#")[0])
    raise UsageError(f"{path}: no top-level duration_s")


# --- the table ---------------------------------------------------------------------------------


def fmt(v, spec="{:.3f}"):
    return "–" if v is None else spec.format(v)


def table(rows):
    names = {0: "normal", 1: "hold", 2: "descent"}
    lines = ["| target | action | at [s] | detection [s] | failsafe [s after] | resume [s] | "
             "peak EE [mm] | back <1 cm [s] | limits (cmd / clips) | lost | exits |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if "error" in r:
            lines.append(f"| {r['target']} | {r['action']} | – | {r['error']} |||||||")
            continue
        fs = ", ".join(f"{names.get(s, s)} {t:+.3f}" for s, t in r["failsafe"][:6]) or "none"
        if len(r["failsafe"]) > 6:  # packet loss: many short holds
            n = {k: sum(1 for s, _ in r["failsafe"] if s == k) for k in names}
            fs += (f", ... (in all {n[1]} holds, {n[2]} descents, last "
                   f"{names.get(r['failsafe'][-1][0])} {r['failsafe'][-1][1]:+.3f})")
        det = fmt(r["detection_s"])
        if r.get("detection_state"):
            det += f" ({r['detection_state']})"
        exits = ", ".join(f"{k} {v}" for k, v in sorted(r["exit_statuses"].items())) or "all 0"
        if r["restarted_exit"] is not None:
            exits += f"; restarted {r['restarted_exit']}"
        lines.append(
            f"| {r['target']} | {r['action']} | {fmt(r['at_plant_s'], '{:.2f}')} | {det} | {fs} | "
            f"{fmt(r['resume_s'])} | {fmt(r['peak_ee_mm'], '{:.1f}')} | "
            f"{fmt(r['back_within_1cm_s'], '{:.2f}')} | {r['commands_outside_limits']} / "
            f"{fmt(r['plant_clips'], '{}')} | {r['truth_lost']} of {r['truth_rows'] + r['truth_lost']} "
            f"| {exits} |")
    return "\n".join(lines) + "\n"


def event_from_truth(out, what, plant_s):
    """An event noted by plant time only: its monotonic time is the recorder's receive time of
    the first truth sample at or after it."""
    rows, c = read_csv(os.path.join(out, "amsys_truth.csv"))
    mono = None
    for r in rows:
        if int(r[c["stamp_ns[ns]"]]) * 1e-9 >= plant_s:
            mono = int(r[c["recv_ns[ns]"]])
            break
    return {"what": what, "mono_ns": mono or 0, "plant_s": plant_s}


def reevaluate(args):
    """The table again from OUT/campaign.jsonl (what each run did) and the run folders."""
    path = os.path.join(args.out, "campaign.jsonl")
    try:
        with open(path) as f:
            old = [json.loads(line) for line in f if line.strip()]
    except OSError as e:
        print(f"{PROG}: error: {path}: {e.strerror}", file=sys.stderr)
        return 2
    rows = []
    for r in old:
        run = Run(args, r["target"], "", os.path.join(args.out, f"{r['target']}-{r['action']}"))
        run.action = r["action"]
        run.events = [e if isinstance(e, dict) else event_from_truth(run.out, e[0], e[1])
                      for e in r.get("events", [])]
        run.restart_status = r.get("restarted_exit")
        run.launcher = argparse.Namespace(returncode=r.get("launcher_exit"))
        rows.append(evaluate(run, deployment.SERVICE_IDS, args.window) if run.events else r)
    text = table(rows)
    with open(args.table or os.path.join(args.out, "campaign.md"), "w") as f:
        f.write(text)
    print(text)
    return 0


def main(argv):
    p = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter,
                                epilog="actions:\n" + "\n".join(
                                    f"  {k:8s} {v[1]}" for k, v in ACTIONS.items()))
    p.add_argument("--scenario", required=True, help="scenario file (realtime)")
    p.add_argument("--deployment", default=os.path.join(ROOT, "deploy", "deployments",
                                                        "single-host.yaml"))
    p.add_argument("--targets", default="",
                   help="comma-separated services of the deployment and/or 'record', or 'link' "
                        "(the two-host bench's link) (default: every service but the plant, "
                        "and the recorder)")
    p.add_argument("--actions", default=",".join(ACTIONS), help="comma-separated, from: " +
                   ", ".join(ACTIONS))
    p.add_argument("--at", type=float, default=20.0, help="plant time of the action [s]")
    p.add_argument("--stop-for", type=float, default=0.2, help="sigstop: seconds stopped")
    p.add_argument("--restart-after", type=float, default=1.0, help="restart: seconds dead")
    p.add_argument("--cut-ms", type=int, default=300, help="cut: milliseconds the link is down")
    p.add_argument("--loss", type=int, default=20, help="loss: percent of packets lost")
    p.add_argument("--loss-for", type=float, default=2.0, help="loss: seconds of loss")
    p.add_argument("--window", type=float, default=10.0,
                   help="peak error and recovery are judged over this long after the action [s]")
    p.add_argument("--reevaluate", action="store_true",
                   help="run nothing: read OUT/campaign.jsonl and its run folders again (with "
                        "this --window) and write the table")
    p.add_argument("--out", default=os.path.join(ROOT, "out", "campaign"))
    p.add_argument("--domain", type=int, default=130,
                   help="DDS domain of the runs (one after the other, all stopped in between)")
    p.add_argument("--bin", default=os.environ.get("AMSYS_BIN", os.path.join(ROOT, "build", "bin")))
    p.add_argument("--table", default="", help="Markdown table (default: OUT/campaign.md)")
    p.add_argument("--dry-run", action="store_true", help="list the runs, run nothing")
    try:
        args = p.parse_args(argv)
    except SystemExit as e:
        return 0 if e.code == 0 else 2
    try:
        if not os.path.isfile(args.scenario):
            raise UsageError(f"--scenario: no such file: {args.scenario}")
        args.scenario = os.path.abspath(args.scenario)
        args.deployment = os.path.abspath(args.deployment)
        dep = deployment.load(args.deployment)
        names = [s["name"] for s in dep["services"]]
        targets = [t for t in args.targets.split(",") if t] or \
            [n for n in names if n != "plant"] + ["record"]
        for t in targets:
            if t not in ("record", LINK) and t not in names:
                raise UsageError(f"--targets: '{t}' is not a service of {args.deployment} "
                                 f"({', '.join(names)}) nor 'record' nor 'link'")
        args.bench = bench_of(dep, args.deployment) if LINK in targets else ""
        actions = [a for a in args.actions.split(",") if a]
        for a in actions:
            if a not in ACTIONS:
                raise UsageError(f"--actions: unknown action '{a}' (known: {', '.join(ACTIONS)})")
        duration = scenario_duration(args.scenario)
        if not 0 < args.at < duration:
            raise UsageError(f"--at: must be inside the scenario (0, {duration}) s, got {args.at}")
        if not 0 <= args.domain <= 232:
            raise UsageError(f"--domain: 0..232, got {args.domain}")
        if not 0 < args.cut_ms <= 600000:
            raise UsageError(f"--cut-ms: 1..600000, got {args.cut_ms}")
        if not 0 <= args.loss <= 100 or not 0 < args.loss_for < duration:
            raise UsageError(f"--loss 0..100 and --loss-for inside the scenario, got "
                             f"{args.loss}, {args.loss_for}")
        # The link takes the network actions, a process the others.
        runs = [(t, a) for t in targets for a in actions
                if (t == LINK) == (a in NETWORK_ACTIONS)]
        if not runs:
            raise UsageError("no run: the target link takes the actions "
                             f"{', '.join(sorted(NETWORK_ACTIONS))}, a process the others")
    except (UsageError, deployment.DeploymentError) as e:
        print(f"{PROG}: error: {e}", file=sys.stderr)
        return 2
    if args.reevaluate:
        return reevaluate(args)
    if args.dry_run:
        for i, (t, a) in enumerate(runs):
            print(f"{t} {a} domain {args.domain} -> {os.path.join(args.out, f'{t}-{a}')}")
        return 0
    os.makedirs(args.out, exist_ok=True)
    rows, failed, interrupted = [], 0, False
    signal.signal(signal.SIGTERM, on_term)
    with open(os.path.join(args.out, "campaign.jsonl"), "w") as jl:
        try:
            for i, (t, a) in enumerate(runs):
                print(f"{PROG}: run {i + 1}/{len(runs)}: {t} {a} at t={args.at} s", file=sys.stderr)
                row = one_run(args, dep, t, a, args.domain)
                failed |= "error" in row
                rows.append(row)
                jl.write(json.dumps(row) + "\n")
                jl.flush()
        except KeyboardInterrupt:
            interrupted = True
            print(f"{PROG}: interrupted after {len(rows)} of {len(runs)} runs", file=sys.stderr)
    text = table(rows)
    with open(args.table or os.path.join(args.out, "campaign.md"), "w") as f:
        f.write(text)
    print(text)
    if interrupted:
        return 130
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

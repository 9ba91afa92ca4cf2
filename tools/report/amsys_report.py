#!/usr/bin/python3
"""amsys-report DIR: figures like the paper's Figs. 5-8 and summary.md from a run folder.

DIR is what amsys-sim --out wrote, or a recorder's folder with the same CSV layout (one file per
signal group, first columns seq and t[s], every other column named with its unit). metrics.json
is used when present; so is latency.json (the plant's loop latency, amsys-plant --latency-out),
which goes into metrics.json under "latency" and into fig_latency.png. Writes DIR/fig_faults.png,
fig_quadrotor.png, fig_joints.png, fig_task_space.png, fig_inputs.png, fig_latency.png and
DIR/summary.md. Exit 0 ok, 2 bad usage or folder, 1 failure.
"""

import argparse
import json
import math
import os
import sys

PROG = "amsys-report"

# Table 1 of the paper: the controller's actuator limits (used when metrics.json is absent).
TABLE1_MIN = [0.0, 0.0, 0.0, 0.0, -0.7, -0.4]
TABLE1_MAX = [6.0, 6.0, 6.0, 6.0, 0.7, 0.4]
ACTUATORS = ["rotor1", "rotor2", "rotor3", "rotor4", "joint1", "joint2"]


class UsageError(Exception):
    pass


def load_csv(path):
    """Returns {column name: numpy array} for a CSV of numbers with a header row."""
    import numpy as np

    with open(path, "r", encoding="utf-8") as f:
        header = f.readline().strip().split(",")
    if not header or header[0] != "seq":
        raise UsageError(f"{path}: not an amsys CSV (first column must be 'seq')")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    if data.size == 0:
        data = np.zeros((0, len(header)))
    if data.shape[1] != len(header):
        raise UsageError(f"{path}: {data.shape[1]} values per row, header has {len(header)}")
    return {name: data[:, i] for i, name in enumerate(header)}


def column(table, name):
    if name not in table:
        raise UsageError(f"missing column '{name}'")
    return table[name]


def moving_rms(t, e, window_s=0.5):
    import numpy as np

    if len(t) < 2:
        return np.sqrt(e * e)
    dt = float(np.median(np.diff(t)))
    n = max(1, int(round(window_s / dt)))
    c = np.concatenate(([0.0], np.cumsum(e * e)))
    k = np.arange(len(e))
    lo = np.maximum(0, k + 1 - n)
    return np.sqrt(np.maximum(0.0, c[k + 1] - c[lo]) / (k + 1 - lo))


def event_lines(ax, metrics):
    if not metrics:
        return
    for p in metrics.get("phases", [])[1:]:
        ax.axvline(p["t0_s"], color="0.75", lw=0.6, zorder=0)


def figure_faults(plt, d, faults, metrics):
    t = faults["t[s]"]
    fig, axes = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
    for name in ACTUATORS:
        axes[0].plot(t, column(faults, f"eff_{name}[-]"), label=name)
    axes[0].set_ylabel("efficiency [-]")
    axes[0].set_ylim(-0.05, 1.1)
    axes[0].legend(ncol=3, fontsize=8, loc="lower left")
    axes[0].set_title("Actuator faults and payload (cf. paper Fig. 5)")
    for j in range(4):
        name = f"drag_gain_rotor{j + 1}[-]"
        if name in faults and (faults[name] != 1.0).any():
            axes[0].plot(t, faults[name], "--", label=f"drag gain rotor{j + 1}")
    axes[1].plot(t, column(faults, "payload[kg]"), color="k")
    axes[1].set_ylabel("payload [kg]")
    axes[1].set_xlabel("t [s]")
    for ax in axes:
        event_lines(ax, metrics)
        ax.grid(True, lw=0.3)
    fig.tight_layout()
    out = os.path.join(d, "fig_faults.png")
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def figure_quadrotor(plt, d, truth, ref, metrics):
    t = truth["t[s]"]
    rows = [("x", "x_r", "[m]"), ("y", "y_r", "[m]"), ("z", "z_r", "[m]"),
            ("psi", "psi_r", "[rad]"), ("theta", "theta_r", "[rad]"), ("phi", "phi_r", "[rad]")]
    fig, axes = plt.subplots(3, 2, figsize=(10, 7), sharex=True)
    for ax, (q, r, u) in zip(axes.T.flat, rows):
        ax.plot(t, column(truth, q + u), label=q)
        if ref is not None and (r + u) in ref:
            ax.plot(ref["t[s]"], ref[r + u], "--", label=r)
        ax.set_ylabel(f"{q} {u}")
        ax.grid(True, lw=0.3)
        event_lines(ax, metrics)
        ax.legend(fontsize=7, loc="best")
    for ax in axes[-1]:
        ax.set_xlabel("t [s]")
    fig.suptitle("Quadrotor response and references (cf. paper Fig. 6)")
    fig.tight_layout()
    out = os.path.join(d, "fig_quadrotor.png")
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def figure_joints(plt, d, truth, ref, metrics):
    t = truth["t[s]"]
    fig, axes = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
    for ax, q in zip(axes, ["theta1", "theta2"]):
        ax.plot(t, column(truth, q + "[rad]"), label=q)
        if ref is not None:
            ax.plot(ref["t[s]"], column(ref, q + "_r[rad]"), "--", label=q + "_r")
        ax.set_ylabel(q + " [rad]")
        ax.grid(True, lw=0.3)
        event_lines(ax, metrics)
        ax.legend(fontsize=8)
    axes[-1].set_xlabel("t [s]")
    fig.suptitle("Joint responses and references (cf. paper Fig. 6)")
    fig.tight_layout()
    out = os.path.join(d, "fig_joints.png")
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def figure_task_space(plt, d, truth, ref, metrics):
    import numpy as np

    fig, axes = plt.subplots(5, 1, figsize=(9, 10.5), sharex=True)
    t = truth["t[s]"]
    for ax, c in zip(axes[:3], ["ee_x", "ee_y", "ee_z"]):
        ax.plot(t, column(truth, c + "[m]"), label=c)
        if ref is not None:
            ax.plot(ref["t[s]"], column(ref, c + "_r[m]"), "--", label=c + "_r")
        ax.set_ylabel(c + " [m]")
        ax.legend(fontsize=8)
    if ref is not None and "ee_err[m]" in ref:
        tr = ref["t[s]"]
        e = ref["ee_err[m]"]
        axes[3].plot(tr, e * 100.0, lw=0.6, label="|e| position")
        axes[3].plot(tr, moving_rms(tr, e) * 100.0, lw=1.2, label="0.5 s moving RMS")
        axes[3].axhline(1.0, color="r", ls=":", lw=0.8, label="1 cm")
        axes[3].set_ylabel("EE position\nerror [cm]")
        axes[3].set_ylim(0, max(2.0, min(20.0, float(np.nanmax(e)) * 110.0 if len(e) else 2.0)))
        axes[3].legend(fontsize=7, loc="upper left")
        axes[4].plot(tr, np.degrees(column(ref, "ee_rot_err[rad]")), color="0.3", lw=0.6)
        axes[4].set_ylabel("EE orientation\nerror [deg]")
    axes[-1].set_xlabel("t [s]")
    for ax in axes:
        ax.grid(True, lw=0.3)
        event_lines(ax, metrics)
    fig.suptitle("Task-space response: end-effector position and error (cf. paper Fig. 7)")
    fig.tight_layout()
    out = os.path.join(d, "fig_task_space.png")
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def figure_inputs(plt, d, command, metrics):
    t = command["t[s]"]
    lo, hi = TABLE1_MIN, TABLE1_MAX
    if metrics and "inputs" in metrics:
        lo = [i["limit_min"] for i in metrics["inputs"]]
        hi = [i["limit_max"] for i in metrics["inputs"]]
    names = ["F1[N]", "F2[N]", "F3[N]", "F4[N]", "tau1[Nm]", "tau2[Nm]"]
    fig, axes = plt.subplots(3, 2, figsize=(10, 7), sharex=True)
    for k, (ax, n) in enumerate(zip(axes.T.flat, names)):
        ax.plot(t, column(command, n), lw=0.6)
        ax.axhline(lo[k], color="r", ls="--", lw=0.8)
        ax.axhline(hi[k], color="r", ls="--", lw=0.8)
        span = hi[k] - lo[k]
        ax.set_ylim(lo[k] - 0.08 * span, hi[k] + 0.08 * span)
        ax.set_ylabel(n.replace("[", " ["))
        ax.grid(True, lw=0.3)
        event_lines(ax, metrics)
    for ax in axes[-1]:
        ax.set_xlabel("t [s]")
    fig.suptitle("Control inputs with the limits u_min, u_max (cf. paper Fig. 8)")
    fig.tight_layout()
    out = os.path.join(d, "fig_inputs.png")
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


LATENCY_SERIES = [
    ("loop", "loop: measurement publish -> command receipt (plant's clock)"),
    ("plant_to_estimator", "plant -> estimator"),
    ("estimator", "estimator (receipt -> send)"),
    ("estimator_to_controller", "estimator -> controller"),
    ("controller", "controller (receipt -> send)"),
    ("controller_to_plant", "controller -> plant"),
]


def figure_latency(plt, d, latency):
    """Histograms of the loop and of each hop, log-scaled counts, from the plant's bins."""
    hist = latency.get("histograms", {})
    rows = [(k, label) for k, label in LATENCY_SERIES if hist.get(k)]
    if not rows:
        return None
    fig, axes = plt.subplots(len(rows), 1, figsize=(8, 1.7 * len(rows) + 0.8))
    if len(rows) == 1:
        axes = [axes]
    for ax, (k, label) in zip(axes, rows):
        bins = hist[k]
        lo = [b[0] for b in bins]
        width = [b[1] - b[0] for b in bins]
        count = [b[2] for b in bins]
        ax.bar(lo, count, width=width, align="edge", color="C0", log=True)
        s = latency.get(k, {})
        for q, style in (("p50_us", "-"), ("p99_us", "--"), ("p999_us", ":")):
            if s.get(q) is not None:
                ax.axvline(s[q], color="r", ls=style, lw=0.8, label=f"{q[:-3]} {s[q]:.1f} us")
        ax.set_xscale("log")
        ax.set_ylabel("count")
        ax.set_title(label, fontsize=9)
        ax.legend(fontsize=7, loc="upper right")
        ax.grid(True, lw=0.3)
    axes[-1].set_xlabel("latency [us]")
    fig.tight_layout()
    out = os.path.join(d, "fig_latency.png")
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def latency_lines(latency):
    """The summary's latency section: the table per series, then the period counts."""
    def cell(v):
        return "-" if v is None else f"{v:.1f}"

    lines = ["## Loop latency", "",
             "Wall-clock stamps of each hop's writer and reader (docs/architecture.md, \"Loop latency\"); "
             "the loop on the plant's clock alone.", "",
             "| series | count | min µs | p50 µs | p90 µs | p99 µs | p99.9 µs | max µs |",
             "|---|---|---|---|---|---|---|---|"]
    for k, label in LATENCY_SERIES:
        s = latency.get(k)
        if not s:
            continue
        neg = f" ({s['negative']} negative: clocks not synchronised)" if s.get("negative") else ""
        lines.append(f"| {label}{neg} | {s['count']} | {cell(s['min_us'])} | {cell(s['p50_us'])} | "
                     f"{cell(s['p90_us'])} | {cell(s['p99_us'])} | {cell(s['p999_us'])} | {cell(s['max_us'])} |")
    periods = latency.get("periods", 0)

    def pct(n):
        return f"{100.0 * n / periods:.3f} %" if periods else "-"

    by = latency.get("without_fresh_command_by", {})
    without = latency.get("periods_without_fresh_command", 0)
    lines += ["", "| periods (first to last command) | without a fresh command | of them: command late | "
              "not estimated | estimate not answered | command not received | holds |",
              "|---|---|---|---|---|---|---|",
              f"| {periods} | {without} ({pct(without)}) | {by.get('late', 0)} | {by.get('estimator', 0)} | "
              f"{by.get('controller', 0)} | {by.get('controller_to_plant', 0)} | "
              f"{latency.get('holds', 0)} ({pct(latency.get('holds', 0))}) |", ""]
    return lines


def fmt(v, scale=1.0, digits=2, unit=""):
    if v is None:
        return "not recovered"
    if isinstance(v, float) and math.isnan(v):
        return "nan"
    return f"{v * scale:.{digits}f}{unit}"


def summary(d, metrics, figures):
    lines = [f"# Run summary: {os.path.abspath(d)}", ""]
    if not metrics:
        lines += ["No metrics.json in this folder (a recorder's folder): figures only.", ""]
    else:
        m = metrics
        o = m["overall"]
        run = m.get("run", {})
        lines += [f"Scenario **{m.get('scenario', '?')}**" +
                  (f", profile **{run['profile']}**, seed {run['seed']}, noise "
                   f"{'on' if run['noise'] else 'off'}, faults {'on' if run['faults'] else 'off'}"
                   if run else ""), ""]
        div = "**yes**, at t = %.3f s (%s)" % (m["diverged_at_s"], m["divergence_reason"]) \
            if m["diverged"] else "no"
        lines += [
            "| metric | value |", "|---|---|",
            f"| diverged | {div} |",
            f"| simulated | {m['simulated_s']:.3f} s in {m['steps']} steps |",
            f"| end-effector position error RMS / max | {fmt(o['ee_position_rms_m'], 100, 3, ' cm')}"
            f" / {fmt(o['ee_position_max_m'], 100, 3, ' cm')} |",
            f"| end-effector orientation error RMS / max | "
            f"{fmt(o['ee_orientation_rms_rad'], 180 / math.pi, 3, '°')} / "
            f"{fmt(o['ee_orientation_max_rad'], 180 / math.pi, 3, '°')} |",
            f"| max abs theta / phi | {m['max_abs_theta_rad']:.4f} / {m['max_abs_phi_rad']:.4f} rad |",
            f"| limit violations (steps) | {m['limit_violation_steps']} |",
            f"| last-guard clips (steps, fraction) | {m['clamps']['last_guard_steps']} "
            f"({m['clamps']['last_guard_fraction'] * 100:.3f} %) |",
            f"| plant clips (steps) | {m['clamps']['plant_steps']} |",
            f"| steps with active constraints | {m['constraints']['steps_with_active']} "
            f"(max {m['constraints']['max_active']}, mean QP iterations "
            f"{m['constraints']['mean_qp_iterations']:.3f}, max {m['constraints']['max_qp_iterations']}) |",
            f"| wall time, real-time factor | {m['wall_time_s']:.3f} s, {m['real_time_factor']:.1f}× |",
            "",
            "## ζ tracking RMS", "",
            "| x [mm] | y [mm] | z [mm] | ψ [mrad] | θ1 [mrad] | θ2 [mrad] |", "|---|---|---|---|---|---|",
            "| " + " | ".join(f"{m['zeta_tracking_rms'][k] * 1000:.3f}"
                             for k in ["x", "y", "z", "psi", "theta1", "theta2"]) + " |",
            "",
            "## Phases", "",
            "| phase | from [s] | to [s] | EE RMS [cm] | EE max [cm] | orient. RMS [°] | orient. max [°] |",
            "|---|---|---|---|---|---|---|",
        ]
        for p in m["phases"]:
            lines.append(f"| {p['name']} | {p['t0_s']:.3f} | {p['t1_s']:.3f} | "
                         f"{fmt(p['ee_position_rms_m'], 100, 3)} | {fmt(p['ee_position_max_m'], 100, 3)} | "
                         f"{fmt(p['ee_orientation_rms_rad'], 180 / math.pi, 3)} | "
                         f"{fmt(p['ee_orientation_max_rad'], 180 / math.pi, 3)} |")
        lines += ["", "## Recovery after events (0.5 s moving RMS of the EE error)", "",
                  "| event | at [s] | window to [s] | peak moving RMS [cm] | under 1 cm after | under 1.5 cm after |",
                  "|---|---|---|---|---|---|"]
        for r in m["recovery"]:
            lines.append(f"| {r['event']} | {r['time_s']:.3f} | {r['window_end_s']:.3f} | "
                         f"{fmt(r['peak_moving_rms_m'], 100, 3)} | {fmt(r['under_1cm_s'], 1, 3, ' s')} | "
                         f"{fmt(r['under_1p5cm_s'], 1, 3, ' s')} |")
        lines += ["", "## Inputs against the limits", "",
                  "| actuator | min | max | limit min | limit max | violations |", "|---|---|---|---|---|---|"]
        for i in m["inputs"]:
            lines.append(f"| {i['actuator']} | {i['min']:.4f} | {i['max']:.4f} | {i['limit_min']:g} | "
                         f"{i['limit_max']:g} | {i['violations']} |")
        lines.append("")
    if metrics and metrics.get("latency"):
        lines += latency_lines(metrics["latency"])
    lines += ["## Figures", ""]
    for f in figures:
        lines.append(f"![{os.path.basename(f)}]({os.path.basename(f)})")
    lines.append("")
    with open(os.path.join(d, "summary.md"), "w", encoding="utf-8") as f:
        f.write("\n".join(lines))


def main(argv):
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n\n")[0],
                                 epilog="Files read: truth.csv, reference.csv, command.csv, faults.csv, "
                                        "metrics.json (each optional except truth.csv).")
    ap.add_argument("dir", help="run folder (amsys-sim --out, or a recorder's folder)")
    ap.add_argument("--no-figures", action="store_true", help="write summary.md only")
    try:
        args = ap.parse_args(argv)
    except SystemExit as e:
        return 0 if e.code == 0 else 2
    d = args.dir
    if not os.path.isdir(d):
        raise UsageError(f"{d}: no such folder")
    truth_path = os.path.join(d, "truth.csv")
    if not os.path.exists(truth_path):
        raise UsageError(f"{d}: no truth.csv (not a run folder)")

    metrics = None
    mpath = os.path.join(d, "metrics.json")
    if os.path.exists(mpath):
        with open(mpath, "r", encoding="utf-8") as f:
            try:
                metrics = json.load(f)
            except json.JSONDecodeError as e:
                raise UsageError(f"{mpath}: invalid JSON: {e}")

    # The plant's loop latency goes into metrics.json under "latency" (the file stays the one
    # place of a run's figures).
    lpath = os.path.join(d, "latency.json")
    if os.path.exists(lpath):
        with open(lpath, "r", encoding="utf-8") as f:
            try:
                latency = json.load(f)
            except json.JSONDecodeError as e:
                raise UsageError(f"{lpath}: invalid JSON: {e}")
        if metrics is not None:
            metrics["latency"] = latency
            with open(mpath, "w", encoding="utf-8") as f:
                json.dump(metrics, f, indent=1)
                f.write("\n")
    figures = []
    if not args.no_figures:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        def opt(name):
            p = os.path.join(d, name)
            return load_csv(p) if os.path.exists(p) else None

        truth = load_csv(truth_path)
        ref = opt("reference.csv")
        command = opt("command.csv")
        faults = opt("faults.csv")
        try:
            if faults is not None:
                figures.append(figure_faults(plt, d, faults, metrics))
            figures.append(figure_quadrotor(plt, d, truth, ref, metrics))
            figures.append(figure_joints(plt, d, truth, ref, metrics))
            figures.append(figure_task_space(plt, d, truth, ref, metrics))
            if command is not None:
                figures.append(figure_inputs(plt, d, command, metrics))
            if metrics and metrics.get("latency"):
                fl = figure_latency(plt, d, metrics["latency"])
                if fl:
                    figures.append(fl)
        except UsageError as e:
            raise UsageError(f"{d}: {e}")
    summary(d, metrics, figures)
    print(os.path.join(d, "summary.md"))
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv[1:]))
    except UsageError as e:
        print(f"{PROG}: error: {e}", file=sys.stderr)
        sys.exit(2)
    except Exception as e:  # noqa: BLE001 - one line, exit 1, as every executable
        print(f"{PROG}: error: {e}", file=sys.stderr)
        sys.exit(1)

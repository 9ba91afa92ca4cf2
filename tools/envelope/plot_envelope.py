#!/usr/bin/python3
"""amsys-envelope-plot ENVELOPE_JSON PNG: draws what amsys-envelope measured.

One panel per actuator: fault size across, one row per (onset, plant vehicle); a cell is green when
every seed of it holds, red when none does, in between by the fraction; × marks a cell where some
seed diverged (red without ×: the loop stayed up but missed the recovery criterion). Vertical lines: the largest
loss for which a hover trim exists within the controller's limits, with the payload (solid) and
without (dotted), and within the physical limits with the payload (dashed). When the points were
run with the degradation past the boundary both on and off (amsys-envelope --compare-degrade),
every row appears twice, "degradation off" and "degradation on", and each title gives the first
diverging loss of both. Exit 0 ok, 2 bad input.
"""

import json
import os
import sys

PROG = "amsys-envelope-plot"


def main(argv):
    if len(argv) != 3 or argv[1] in ("-h", "--help"):
        print(__doc__.strip())
        return 0 if len(argv) == 2 else 2
    try:
        with open(argv[1], encoding="utf-8") as f:
            env = json.load(f)
        points = env["points"]
        boundary = env["boundary"]
    except (OSError, ValueError, KeyError) as e:
        print(f"{PROG}: error: {argv[1]}: not an envelope.json ({e})", file=sys.stderr)
        return 2

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import LinearSegmentedColormap

    actuators = []
    for p in points:
        if p["actuator"] not in actuators:
            actuators.append(p["actuator"])
    losses = sorted({p["loss"] for p in points})
    both = len({bool(p.get("give_up_heading", False)) for p in points}) == 2

    def row_of(p):
        return (p["onset_s"], p["vehicle"], bool(p.get("give_up_heading", False)) if both else None)

    rows = []
    for p in points:
        key = row_of(p)
        if key not in rows:
            rows.append(key)
    rows.sort(key=lambda k: (k[0], k[1], k[2] is True))
    cmap = LinearSegmentedColormap.from_list("holds", ["#c0392b", "#f1c40f", "#27ae60"])
    cols = min(3, len(actuators))
    nrows = (len(actuators) + cols - 1) // cols
    fig, axes = plt.subplots(nrows, cols, figsize=(5.2 * cols, 0.55 * len(rows) * nrows + 2.2),
                             squeeze=False)
    step = (losses[1] - losses[0]) if len(losses) > 1 else 0.1
    for i, name in enumerate(actuators):
        ax = axes[i // cols][i % cols]
        grid = [[float("nan")] * len(losses) for _ in rows]
        for r, key in enumerate(rows):
            for c, loss in enumerate(losses):
                sel = [p for p in points if p["actuator"] == name and p["loss"] == loss
                       and row_of(p) == key]
                if sel:
                    grid[r][c] = sum(1 for p in sel if p["holds"]) / len(sel)
                    if any(p["diverged"] for p in sel):
                        ax.text(100 * loss, r, "×", ha="center", va="center", fontsize=11,
                                color="white", zorder=3)
        extent = [100 * (losses[0] - step / 2), 100 * (losses[-1] + step / 2), len(rows) - 0.5, -0.5]
        ax.imshow(grid, cmap=cmap, vmin=0, vmax=1, aspect="auto", extent=extent,
                  interpolation="nearest")
        b = boundary.get(name, {})
        for value, style, label in (
                (b.get("controller_limits", {}).get("payload"), "-", "trim within controller limits, payload"),
                (b.get("controller_limits", {}).get("no_payload"), ":", "... without payload"),
                (b.get("physical_limits", {}).get("payload"), "--", "trim within physical limits, payload")):
            if value is not None and value < 1.0:
                ax.axvline(100 * value, color="black", linestyle=style, linewidth=1.6, label=label)
        lines = [v for v in (b.get("physical_limits", {}).get("payload"),
                             b.get("controller_limits", {}).get("no_payload")) if v is not None]
        right = max([extent[1]] + [min(100.0, 100 * v + 5) for v in lines if v < 1.0])
        ax.set_xlim(extent[0], right)
        ax.set_yticks(range(len(rows)))
        def label(key):
            o, v, d = key
            text = f"{o:g} s, {os.path.basename(v).replace('.yaml', '')}"
            return text if d is None else text + (", degradation on" if d else ", degradation off")

        ax.set_yticklabels([label(k) for k in rows], fontsize=8)
        if both:
            def first(mode):
                v = env.get("by_degradation", {}).get(mode, {}).get("diverges_from", {}).get(name)
                return "none" if v is None else f"{100 * v:.0f} %"
            ax.set_title(f"{name} diverges from: {first('off')} off, {first('on')} on",
                         fontsize=9)
        else:
            breaks = env.get("breaks_at", {}).get(name)
            ax.set_title(f"{name}: " + ("holds at every swept loss" if breaks is None
                                        else f"first fails at {100 * breaks:.0f} %"), fontsize=10)
        ax.set_xlabel("efficiency loss [%]")
        if i == 0:
            ax.legend(fontsize=7, loc="lower left")
    for j in range(len(actuators), nrows * cols):
        axes[j // cols][j % cols].axis("off")
    run = env.get("run", {})
    fig.suptitle(f"Passive fault tolerance: profile {run.get('profile', '?')}, "
                 f"{run.get('runs', len(points))} runs; green: every seed holds (no divergence, "
                 f"no limit violation, EE back within 1 cm in {run.get('recover_within_s', 2):g} s); "
                 f"×: diverged",
                 fontsize=10)
    fig.tight_layout()
    try:
        fig.savefig(argv[2], dpi=110)
    except OSError as e:
        print(f"{PROG}: error: {argv[2]}: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))

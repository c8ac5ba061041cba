#!/usr/bin/python3
"""Plots of a crawlsim trajectory.csv, after the figures of the paper.

    plot_trajectory.py targets       CSV --out PNG [--t0 S] [--t1 S] [--mark-times 10,20]
    plot_trajectory.py arms          CSV [CSV2] --out PNG [--labels "crawl,crawl and reach"]
    plot_trajectory.py superposition CSV --out PNG [--arm left|right] [--t0 S] [--t1 S]
    plot_trajectory.py discrete      CSV --out PNG        (a CSV with columns t,u,v,g)
    plot_trajectory.py course        RUN_DIR --out PNG    (top view: marks, hand landings, torso path)

Every subcommand takes --t0/--t1 (time window, s), --mark-times (vertical lines at those
times, s), --title and --dpi. Exit status: 0 written; 2 bad input (missing file, missing
column, unreadable value, empty window), with a message that names the file and column.

Uses Debian's python3-matplotlib and python3-numpy (tools/setup.sh installs them), hence
the /usr/bin/python3 shebang.
"""

import argparse
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

PROG = "plot_trajectory.py"

ARMS = ("left_arm", "right_arm")
LEGS = ("left_leg", "right_leg")
LIMBS = ARMS + LEGS

# The paper's convention: left limb dash-dot, right limb plain.
STYLE = {"left": "-.", "right": "-"}
COLOR = {
    "left_arm": "tab:blue",
    "right_arm": "tab:red",
    "left_leg": "tab:green",
    "right_leg": "tab:orange",
}


class InputError(Exception):
    """Bad input: reported as one line, exit status 2."""


# ---------------------------------------------------------------------------- loading


def load_columns(path, columns):
    """Reads the named columns of a CSV (header row, numbers below) into float arrays.

    Only the requested columns are converted, so wide logs load quickly. A last row with
    the wrong number of fields (a log cut off mid-write) is dropped with a warning; any
    other malformed row is an error naming the line.
    """
    if not os.path.exists(path):
        raise InputError(f"{path}: no such file")
    if os.path.isdir(path):
        raise InputError(f"{path}: is a directory, expected a CSV file")
    try:
        with open(path, newline="", encoding="utf-8") as f:
            lines = f.read().splitlines()
    except (OSError, UnicodeDecodeError) as e:
        raise InputError(f"{path}: cannot read: {e}") from e

    if not lines or not lines[0].strip():
        raise InputError(f"{path}: empty file (expected a header row)")
    header = [h.strip() for h in lines[0].split(",")]
    index = {name: i for i, name in enumerate(header)}
    missing = [c for c in columns if c not in index]
    if missing:
        shown = ", ".join(header[:8]) + (", ..." if len(header) > 8 else "")
        names = ", ".join(f"'{c}'" for c in missing)
        plural = "s" if len(missing) > 1 else ""
        raise InputError(f"{path}: missing column{plural} {names} (header has: {shown})")

    wanted = [index[c] for c in columns]
    body = [(n, ln) for n, ln in enumerate(lines[1:], start=2) if ln.strip()]
    values = np.empty((len(body), len(columns)))
    kept = 0
    for k, (lineno, line) in enumerate(body):
        fields = line.split(",")
        if len(fields) != len(header):
            if k == len(body) - 1:
                print(f"{PROG}: warning: {path}:{lineno}: last row has {len(fields)} "
                      f"fields, header has {len(header)}; ignoring it (truncated log?)",
                      file=sys.stderr)
                break
            raise InputError(f"{path}:{lineno}: {len(fields)} fields, header has "
                             f"{len(header)}")
        for j, col in enumerate(wanted):
            try:
                values[kept, j] = float(fields[col])
            except ValueError:
                raise InputError(f"{path}:{lineno}: column '{columns[j]}': not a number: "
                                 f"{fields[col].strip()!r}") from None
        kept += 1
    if kept == 0:
        raise InputError(f"{path}: no data rows")
    return {c: values[:kept, j] for j, c in enumerate(columns)}


def window(data, path, t0, t1):
    """Restricts every column to t0 <= t <= t1."""
    t = data["t"]
    keep = np.ones_like(t, dtype=bool)
    if t0 is not None:
        keep &= t >= t0
    if t1 is not None:
        keep &= t <= t1
    if not keep.any():
        raise InputError(f"{path}: no samples in the window t0={t0} t1={t1} "
                         f"(the log covers {t[0]:g} to {t[-1]:g} s)")
    return {k: v[keep] for k, v in data.items()}


def load(path, columns, args):
    cols = ["t"] + [c for c in columns if c != "t"]
    return window(load_columns(path, cols), path, args.t0, args.t1)


# ---------------------------------------------------------------------------- helpers


def parse_times(text):
    if text is None or not text.strip():
        return []
    out = []
    for item in text.split(","):
        try:
            out.append(float(item))
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"not a number: {item.strip()!r} (expected e.g. 10,20)")
    return out


def mark(ax, times):
    for tm in times:
        ax.axvline(tm, color="0.35", linestyle=":", linewidth=1.2, zorder=0)


def legend(ax):
    ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=9, frameon=False)


def finish(fig, args, default_title):
    fig.suptitle(args.title or default_title, fontsize=12)
    out_dir = os.path.dirname(os.path.abspath(args.out))
    os.makedirs(out_dir, exist_ok=True)
    try:
        fig.savefig(args.out, dpi=args.dpi)
    except (OSError, ValueError) as e:
        raise InputError(f"{args.out}: cannot write: {e}") from e
    plt.close(fig)
    print(args.out)


def side(limb):
    return limb.split("_")[0]


def run_label(path):
    """'out/crawl/trajectory.csv' -> 'crawl'; 'foo.csv' -> 'foo'."""
    base = os.path.splitext(os.path.basename(path))[0]
    if base == "trajectory":
        parent = os.path.basename(os.path.dirname(os.path.abspath(path)))
        return parent or base
    return base


# ---------------------------------------------------------------------------- plots


def cmd_targets(args):
    """Figure 4: shoulder- and hip-flexion targets, and the oscillators' x."""
    cols = ([f"{s}_shoulder_flex_target" for s in ("left", "right")]
            + [f"{s}_hip_flex_target" for s in ("left", "right")]
            + [f"{limb}_osc_x" for limb in LIMBS])
    d = load(args.csv, cols, args)
    t = d["t"]
    fig, axes = plt.subplots(3, 1, figsize=(10, 8), sharex=True, layout="constrained")

    ax = axes[0]
    for limb in ARMS:
        s = side(limb)
        ax.plot(t, d[f"{s}_shoulder_flex_target"], STYLE[s], color=COLOR[limb],
                label=f"{s} arm")
    ax.set_title("Shoulder flexion target")
    ax.set_ylabel("angle [rad]")

    ax = axes[1]
    for limb in LEGS:
        s = side(limb)
        ax.plot(t, d[f"{s}_hip_flex_target"], STYLE[s], color=COLOR[limb],
                label=f"{s} leg")
    ax.set_title("Hip flexion target")
    ax.set_ylabel("angle [rad]")

    ax = axes[2]
    for limb in LIMBS:
        ax.plot(t, d[f"{limb}_osc_x"], STYLE[side(limb)], color=COLOR[limb],
                label=limb.replace("_", " "))
    ax.set_title("Oscillator state x")
    ax.set_ylabel("x [rad]")
    ax.set_xlabel("time [s]")

    for ax in axes:
        ax.grid(True, alpha=0.3)
        mark(ax, args.mark_times)
        legend(ax)
    finish(fig, args, f"Target trajectories — {run_label(args.csv)}")


def cmd_arms(args):
    """Figures 8/11: shoulder flexion, actual vs target, one row per run."""
    paths = [args.csv] + ([args.csv2] if args.csv2 else [])
    labels = [run_label(p) for p in paths]
    if args.labels:
        given = [s.strip() for s in args.labels.split(",")]
        if len(given) != len(paths):
            raise InputError(f"--labels: {len(given)} label(s) for {len(paths)} CSV file(s)")
        labels = given
    cols = [f"{s}_shoulder_flex_{kind}" for s in ("left", "right")
            for kind in ("angle", "target")]
    runs = [load(p, cols, args) for p in paths]

    fig, axes = plt.subplots(len(runs), 2, figsize=(12, 3.6 * len(runs) + 0.6),
                             sharex=True, sharey=True, squeeze=False, layout="constrained")
    for r, (d, label) in enumerate(zip(runs, labels)):
        for c, (kind, what) in enumerate((("angle", "actual"), ("target", "target"))):
            ax = axes[r][c]
            for limb in ARMS:
                s = side(limb)
                ax.plot(d["t"], d[f"{s}_shoulder_flex_{kind}"], STYLE[s],
                        color=COLOR[limb], label=f"{s} arm")
            ax.set_title(f"{label}: {what} shoulder flexion")
            ax.grid(True, alpha=0.3)
            mark(ax, args.mark_times)
            if c == 0:
                ax.set_ylabel("angle [rad]")
            if r == len(runs) - 1:
                ax.set_xlabel("time [s]")
            ax.tick_params(labelleft=True)
    legend(axes[0][1])
    finish(fig, args, "Shoulder flexion: actual and target")


def cmd_superposition(args):
    """Figure 6: rhythmic + discrete = target, for one arm's shoulder flexion."""
    j = f"{args.arm}_shoulder_flex"
    d = load(args.csv, [f"{j}_rhythmic", f"{j}_discrete", f"{j}_target"], args)
    t = d["t"]
    fig, ax = plt.subplots(figsize=(10, 4.5), layout="constrained")
    # The sum is drawn wide and pale underneath, so that the rhythmic curve stays visible
    # where the discrete part is zero (and the two coincide).
    ax.plot(t, d[f"{j}_target"], "-", color="0.55", linewidth=3.0, zorder=1,
            label="target = rhythmic + discrete")
    ax.plot(t, d[f"{j}_rhythmic"], "-.", color="tab:blue", linewidth=1.4, zorder=3,
            label="rhythmic")
    ax.plot(t, d[f"{j}_discrete"], "--", color="tab:green", linewidth=1.4, zorder=2,
            label="discrete")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("angle [rad]")
    ax.grid(True, alpha=0.3)
    mark(ax, args.mark_times)
    legend(ax)
    finish(fig, args, f"Superposition of primitives — {args.arm} shoulder flexion "
                      f"({run_label(args.csv)})")


def cmd_discrete(args):
    """Figure 5: the discrete primitive's position u (with goal g) and velocity v."""
    d = load(args.csv, ["u", "v", "g"], args)
    t = d["t"]
    fig, axes = plt.subplots(2, 1, figsize=(10, 6), sharex=True, layout="constrained")
    ax = axes[0]
    ax.plot(t, d["u"], "-", color="tab:blue", label="position u")
    ax.plot(t, d["g"], "--", color="black", label="goal g")
    ax.set_title("Position")
    ax.set_ylabel("u [rad]")
    ax = axes[1]
    ax.plot(t, d["v"], "-", color="tab:red", label="velocity v")
    ax.set_title("Velocity")
    ax.set_ylabel("v [rad/s]")
    ax.set_xlabel("time [s]")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        mark(ax, args.mark_times)
        legend(ax)
    finish(fig, args, f"Discrete primitive — {run_label(args.csv)}")


def cmd_course(args):
    """Top view of a run with marks: the torso's path, every hand landing, each mark's disc
    (green reached, red not) with its id, from RUN_DIR's trajectory.csv and summary.json."""
    import json
    run = args.run_dir
    summary_path = os.path.join(run, "summary.json")
    try:
        with open(summary_path) as f:
            summary = json.load(f)
    except OSError as e:
        raise InputError(f"{summary_path}: {e.strerror}")
    except ValueError as e:
        raise InputError(f"{summary_path}: not JSON ({e})")
    for key in ("marks", "touchdowns"):
        if key not in summary:
            raise InputError(f"{summary_path}: no '{key}' key")
    d = load(os.path.join(run, "trajectory.csv"), ["torso_x", "torso_y"], args)
    fig, ax = plt.subplots(figsize=(12, 4.5), layout="constrained")
    ax.plot(d["torso_x"], d["torso_y"], "-", color="0.5", linewidth=1.2, label="torso")
    for arm, color in (("left_arm", "tab:blue"), ("right_arm", "tab:orange")):
        pts = [(td["x"], td["y"]) for td in summary["touchdowns"] if td["limb"] == arm
               and (args.t0 is None or td["t"] >= args.t0) and (args.t1 is None or td["t"] <= args.t1)]
        if pts:
            ax.plot([p[0] for p in pts], [p[1] for p in pts], "o", markersize=3.5, color=color,
                    label=f"{arm.replace('_', ' ')} landings")
    for m in summary["marks"]:
        ok = bool(m.get("reached"))
        ax.add_patch(plt.Circle((m["x"], m["y"]), m.get("radius", 0.03), fill=False, linewidth=1.6,
                                color="tab:green" if ok else "tab:red"))
        ax.annotate(m["id"], (m["x"], m["y"]), textcoords="offset points", xytext=(0, 9),
                    ha="center", fontsize=7, color="tab:green" if ok else "tab:red")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(True, alpha=0.3)
    legend(ax)
    reached = sum(1 for m in summary["marks"] if m.get("reached"))
    finish(fig, args, f"Top view — {os.path.basename(os.path.normpath(run))}: "
                      f"{reached} of {len(summary['marks'])} marks reached (green)")


# ---------------------------------------------------------------------------- main


def build_parser():
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--out", required=True, metavar="PNG", help="image to write")
    common.add_argument("--t0", type=float, metavar="S", help="start of the time window [s]")
    common.add_argument("--t1", type=float, metavar="S", help="end of the time window [s]")
    common.add_argument("--mark-times", type=parse_times, default=[], metavar="T1,T2",
                        help="draw vertical lines at these times [s], e.g. 10,20")
    common.add_argument("--title", help="override the figure title")
    common.add_argument("--dpi", type=int, default=120, help="resolution (default 120)")

    p = argparse.ArgumentParser(
        prog=PROG, description="Plots of a crawlsim trajectory.csv.",
        epilog="Exit status: 0 written, 2 bad input (missing file or column).")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", required=True)

    s = sub.add_parser("targets", parents=[common],
                       help="shoulder/hip flexion targets and oscillator x (Fig. 4)")
    s.add_argument("csv", metavar="CSV")
    s.set_defaults(func=cmd_targets)

    s = sub.add_parser("arms", parents=[common],
                       help="shoulder flexion actual vs target, one or two runs (Figs. 8/11)")
    s.add_argument("csv", metavar="CSV")
    s.add_argument("csv2", metavar="CSV2", nargs="?")
    s.add_argument("--labels", metavar="A,B",
                   help="row labels, one per CSV (default: the run directory's name)")
    s.set_defaults(func=cmd_arms)

    s = sub.add_parser("superposition", parents=[common],
                       help="rhythmic + discrete = target for one shoulder (Fig. 6)")
    s.add_argument("csv", metavar="CSV")
    s.add_argument("--arm", choices=("left", "right"), default="left")
    s.set_defaults(func=cmd_superposition)

    s = sub.add_parser("discrete", parents=[common],
                       help="discrete primitive u, g and v from a t,u,v,g CSV (Fig. 5)")
    s.add_argument("csv", metavar="CSV")
    s.set_defaults(func=cmd_discrete)

    s = sub.add_parser("course", parents=[common],
                       help="top view of a run's marks, hand landings and torso path")
    s.add_argument("run_dir", metavar="RUN_DIR")
    s.set_defaults(func=cmd_course)
    return p


def main(argv=None):
    args = build_parser().parse_args(argv)
    if args.t0 is not None and args.t1 is not None and args.t0 >= args.t1:
        print(f"{PROG}: error: --t0 ({args.t0}) must be less than --t1 ({args.t1})",
              file=sys.stderr)
        return 2
    try:
        args.func(args)
    except InputError as e:
        print(f"{PROG}: error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())

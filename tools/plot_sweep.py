#!/usr/bin/python3
"""Plots of a crawlsim sweep's results.csv.

  tools/plot_sweep.py heatmap results.csv --x dx --y dy [--facet hand] --out map.png
      success/error map over two axes: colour = placement error of marks reached within
      3 cm, grey = not reached (or error > 3 cm), a red cross = the robot fell.
  tools/plot_sweep.py outcome results.csv --param cpg.mu --out mu.png
      fraction reached and mean error against one axis.
"""
import argparse
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def load(path):
    try:
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        sys.exit(f"plot_sweep: {e}")
    if not rows:
        sys.exit(f"plot_sweep: {path}: no rows")
    return rows


def need(rows, path, *cols):
    for c in cols:
        if c not in rows[0]:
            sys.exit(f"plot_sweep: {path}: no column '{c}' (columns: {', '.join(rows[0].keys())})")


def good(r, tol):
    return r["reached"] == "1" and r["error_m"] not in ("", None) and float(r["error_m"]) <= tol and r["fell"] != "1"


def heatmap(args):
    rows = load(args.csv)
    need(rows, args.csv, args.x, args.y, "reached", "error_m", "fell")
    # --facet a,b: one panel per combination of the columns' values.
    cols = args.facet.split(",") if args.facet else []
    if cols:
        need(rows, args.csv, *cols)
    key = lambda r: tuple(r[c] for c in cols)
    facets = sorted({key(r) for r in rows}) if cols else [None]
    fig, axes = plt.subplots(1, len(facets), figsize=(5.5 * len(facets), 4.6), squeeze=False)
    for ax, facet in zip(axes[0], facets):
        sub = [r for r in rows if facet is None or key(r) == facet]
        xs = sorted({float(r[args.x]) for r in sub})
        ys = sorted({float(r[args.y]) for r in sub})
        grid = np.full((len(ys), len(xs)), np.nan)
        for r in sub:
            i, j = ys.index(float(r[args.y])), xs.index(float(r[args.x]))
            if good(r, args.tol):
                grid[i, j] = 100 * float(r["error_m"])
        ax.imshow(np.ones_like(grid), cmap="Greys", vmin=0, vmax=4, origin="lower", aspect="auto",
                  extent=[-0.5, len(xs) - 0.5, -0.5, len(ys) - 0.5])
        im = ax.imshow(grid, cmap="viridis", vmin=0, vmax=100 * args.tol, origin="lower", aspect="auto",
                       extent=[-0.5, len(xs) - 0.5, -0.5, len(ys) - 0.5])
        for r in sub:
            i, j = ys.index(float(r[args.y])), xs.index(float(r[args.x]))
            if r["fell"] == "1":
                ax.plot(j, i, "rx", ms=10, mew=2)
        ax.set_xticks(range(len(xs)), [f"{100 * v:+.0f}" for v in xs])
        ax.set_yticks(range(len(ys)), [f"{100 * v:+.0f}" for v in ys])
        ax.set_xlabel(f"{args.x} [cm]")
        ax.set_ylabel(f"{args.y} [cm]")
        n_ok = sum(good(r, args.tol) for r in sub)
        n_fell = sum(r["fell"] == "1" for r in sub)
        label = ", ".join(f"{c} = {v}" for c, v in zip(cols, facet)) if facet else ""
        ax.set_title((label + "\n" if label else "") +
                     f"{n_ok}/{len(sub)} within {100 * args.tol:.0f} cm, {n_fell} fell (x)", fontsize=9)
        fig.colorbar(im, ax=ax, label="placement error [cm] (grey: missed)")
    fig.suptitle(args.title or "mark reached within tolerance, by offset from the natural landing")
    fig.tight_layout()
    fig.savefig(args.out, dpi=args.dpi)
    print(args.out)


def outcome(args):
    rows = load(args.csv)
    need(rows, args.csv, args.param, "reached", "error_m", "fell")
    vals = sorted({float(r[args.param]) for r in rows})
    frac, err, falls = [], [], []
    for v in vals:
        sub = [r for r in rows if float(r[args.param]) == v]
        frac.append(np.mean([good(r, args.tol) for r in sub]))
        e = [float(r["error_m"]) for r in sub if r["error_m"]]
        err.append(100 * np.mean(e) if e else np.nan)
        falls.append(np.mean([r["fell"] == "1" for r in sub]))
    fig, ax = plt.subplots(figsize=(6.5, 4))
    ax.plot(vals, frac, "o-", label=f"reached within {100 * args.tol:.0f} cm")
    ax.plot(vals, falls, "s--", color="tab:red", label="fell")
    ax.set_xlabel(args.param)
    ax.set_ylabel("fraction of points")
    ax.set_ylim(-0.05, 1.05)
    ax2 = ax.twinx()
    ax2.plot(vals, err, "^:", color="tab:green", label="mean error [cm]")
    ax2.set_ylabel("mean placement error [cm]")
    fig.legend(loc="lower center", ncol=3, fontsize=8)
    ax.set_title(args.title or f"outcome against {args.param}")
    fig.tight_layout(rect=(0, 0.08, 1, 1))
    fig.savefig(args.out, dpi=args.dpi)
    print(args.out)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sp = p.add_subparsers(dest="cmd", required=True)
    h = sp.add_parser("heatmap")
    h.add_argument("csv")
    h.add_argument("--x", default="dx")
    h.add_argument("--y", default="dy")
    h.add_argument("--facet", default="hand")
    o = sp.add_parser("outcome")
    o.add_argument("csv")
    o.add_argument("--param", required=True)
    for q in (h, o):
        q.add_argument("--out", required=True)
        q.add_argument("--tol", type=float, default=0.03)
        q.add_argument("--title")
        q.add_argument("--dpi", type=int, default=120)
    args = p.parse_args()
    {"heatmap": heatmap, "outcome": outcome}[args.cmd](args)


if __name__ == "__main__":
    main()

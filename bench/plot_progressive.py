#!/usr/bin/env python3
"""Progressive photon mapping against Mitsuba 3, from committed bench JSON.

For every bench/results/progressive/<scene>-<commit>.json (progressive_bench
--json) beside bench/results/side-by-side/<scene>.csv (bench/side_by_side.py):
one log-log plot of RMSE against time, raw and net of the reference's noise
(scenes/reference-noise.json), photonmap's passes beside Mitsuba 3's ladder;
and a markdown summary: time to a net RMSE of 0.006, the curve's log-log
slope past 10 s, the first refinement's cost, and the region table.

Time is CPU seconds / 2 for both renderers ("seconds on 2 dedicated cores"),
robust to the other work on this machine; wall times are in the JSON/CSV.

  /usr/bin/python3 bench/plot_progressive.py [--out docs/progressive.png] [--md bench/results/progressive/summary.md]
"""
import argparse
import csv
import json
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
THREADS = 2
TARGET = 0.006


def net(rmse, residual):
    return math.sqrt(max(0.0, rmse * rmse - residual * residual))


def slope(points):
    """Least-squares slope of log(error) against log(time)."""
    xs = [math.log(t) for t, _ in points]
    ys = [math.log(e) for _, e in points]
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    sxx = sum((x - mx) ** 2 for x in xs)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx if sxx > 0 else float("nan")


def mitsuba_curve(scene):
    path = ROOT / "bench/results/side-by-side" / f"{scene}.csv"
    if not path.exists():
        return []
    rows = [r for r in csv.DictReader(open(path)) if r["renderer"].startswith("mitsuba")]
    return [(float(r["cpu_s"]) / THREADS, float(r["rmse"])) for r in rows]


def newest(scene_files):
    by_scene = {}
    for p in scene_files:
        d = json.load(open(p))
        if d["scene"] not in by_scene or p.stat().st_mtime > by_scene[d["scene"]][0]:
            by_scene[d["scene"]] = (p.stat().st_mtime, p, d)
    return {s: (p, d) for s, (_, p, d) in sorted(by_scene.items())}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=str(ROOT / "docs/progressive.png"))
    ap.add_argument("--md", default=str(ROOT / "bench/results/progressive/summary.md"))
    args = ap.parse_args()
    noise = json.load(open(ROOT / "scenes/reference-noise.json"))
    runs = newest(sorted((ROOT / "bench/results/progressive").glob("*.json")))
    fig, axes = plt.subplots(1, len(runs), figsize=(5.2 * len(runs), 4.4), squeeze=False)
    lines = ["| scene | passes | CPU s / 2 | load | raw RMSE | net RMSE | time to net 0.006 | slope past 10 s | "
             "first refinement | Mitsuba 3 net at that time | Mitsuba 3 to 0.006 (extrapolated) |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    regions_md = []
    held_note = []
    for ax, (scene, (path, d)) in zip(axes[0], runs.items()):
        residual = noise[scene]["residual_rmse"]
        curve = [(c["cpu_s"] / THREADS, c["rmse"]) for c in d["curve"]]
        curve_net = [(t, net(e, residual)) for t, e in curve]
        ms = mitsuba_curve(scene)
        ms_net = [(t, net(e, residual)) for t, e in ms]
        ax.loglog(*zip(*curve), "-", color="tab:blue", alpha=0.35, label="photonmap converge (raw)")
        ax.loglog(*zip(*curve_net), "-", color="tab:blue", label="photonmap converge (net)")
        if ms:
            ax.loglog(*zip(*ms), "o-", color="tab:red", alpha=0.35, ms=3, label="Mitsuba 3 (raw)")
            ax.loglog(*zip(*ms_net), "o-", color="tab:red", ms=3, label="Mitsuba 3 (net)")
        held = [(c["cpu_s"] / THREADS, net(c["held_rmse"], residual)) for c in d["curve"] if c.get("held_rmse", -1) > 0]
        if held:
            ax.loglog(*zip(*held), "--", color="tab:green", label="photonmap, held regions (net)")
        ax.axhline(TARGET, color="grey", lw=0.8, ls="--")
        ax.set_title(scene)
        ax.set_xlabel("CPU seconds / 2")
        ax.set_ylabel("RMSE against the reference")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
        reached = next((t for t, e in curve_net if e <= TARGET), None)
        late = [(t, e) for t, e in curve_net if t >= 10.0 and e > 0]
        s = slope(late) if len(late) >= 3 else float("nan")
        t_end, e_end = curve_net[-1]
        ms_at = ""
        ms_to = ""
        if ms_net:
            # Mitsuba's RMSE falls as t^-1/2: extrapolate from its longest run.
            t_m, e_m = ms_net[-1]
            ms_at = f"{e_m * math.sqrt(t_m / t_end):.4f}"
            ms_to = f"{t_m * (e_m / TARGET) ** 2:.0f} s"
        loads = [c["load1"] for c in d["curve"] if "load1" in c]
        load = f"{min(loads):.1f}–{max(loads):.1f}" if loads else "?"
        if held:
            held_note.append(f"{scene}, held regions only: net RMSE {held[0][1]:.4f} after the first pass, "
                             f"{held[-1][1]:.4f} at {held[-1][0]:.0f} s, slope past 10 s "
                             f"{slope([p for p in held if p[0] >= 10.0]):.2f}.")
        lines.append(f"| {scene} | {d['passes']} | {t_end:.0f} | {load} | {d['rmse']:.4f} | {e_end:.4f} | "
                     f"{'%.0f s' % reached if reached else 'not reached'} | {s:.2f} | "
                     f"{d['curve'][0]['pass_s']:.1f} s wall | {ms_at} | {ms_to} |")
        regions_md.append(f"\n**{scene}** ({path.name}): region mean / reference, ± standard error\n")
        regions_md.append("| region | ratio | ± SE | within 0.5 % or 2 SE |\n|---|---|---|---|")
        for r in d["regions"]:
            se = r["standard_error"] / r["reference"] if r["reference"] else 0.0
            ok = abs(r["ratio"] - 1.0) <= max(0.005, 2 * se)
            regions_md.append(f"| {r['region']} | {r['ratio']:.4f} | {se:.4f} | {'yes' if ok else 'no'} |")
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)
    Path(args.md).write_text("\n".join(lines) + "\n\n" + "\n".join(held_note) + "\n" + "\n".join(regions_md) + "\n")
    print("\n".join(lines))
    print("\n".join(regions_md))


if __name__ == "__main__":
    main()

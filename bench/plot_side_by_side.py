#!/usr/bin/env python3
"""Plots and tables for bench/side_by_side.py: for every <dir>/side-by-side/<scene>.csv,
<scene>_vs_mitsuba.png (RMSE vs time, both renderers, log-log) and one
side_by_side.md with the equal-time comparison at photonmap's presets.

Time is CPU seconds / threads ("seconds on 2 dedicated cores"), robust to the
other work sharing this machine; wall clocks are in the CSV and the table.
Mitsuba's error at photonmap's time is interpolated on its own log-log curve
(RMSE ~ t^-1/2 between ladder points)."""
import csv
import json
import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
THREADS = 2
PRESETS = {"quality=preview": "preview", "quality=default": "default", "quality=final": "final"}
# Regions of cornell-plastic held to its reference (scenes/cornell-plastic/README.md's
# table; CornellPlasticReference holds the same six): the ones where Mitsuba's dielectric
# model choice moves the region mean by < 1 %. Not held: floor_front (seen at ~75 deg,
# 1.15 %) and copper_highlight (1.57 %). Until 19 Dec this list named copper_sphere,
# matte_sphere and the two unheld regions, leaving out the four walls.
HELD = {"cornell-plastic": ["back_wall", "left_wall_red", "right_wall_green", "ceiling", "copper_sphere",
                            "matte_sphere"]}


def load(path):
    rows = []
    for r in csv.DictReader(open(path)):
        rows.append({k: (float(v) if k not in ("scene", "renderer", "config") else v) for k, v in r.items()})
    return rows


def held_rmse(scene, row):
    """RMSE over the union of the held regions (pixel-weighted; the rectangles do not overlap)."""
    if scene not in HELD:
        return None
    regs = json.loads((ROOT / "scenes" / scene / "regions.json").read_text())[scene]
    se = n = 0.0
    for name in HELD[scene]:
        x0, y0, x1, y1 = regs[name]
        px = (x1 - x0) * (y1 - y0)
        se += row[f"rmse_{name}"] ** 2 * px
        n += px
    return math.sqrt(se / n)


def net(rmse, residual):
    """RMSE net of the reference's own noise (scenes/reference-noise.json), in quadrature."""
    return math.sqrt(max(0.0, rmse * rmse - residual * residual))


def at_time(points, t):
    """Log-log interpolation (or extrapolation with slope -1/2) of (time, rmse) at time t."""
    pts = sorted(points)
    if t <= pts[0][0]:
        return pts[0][1] * math.sqrt(pts[0][0] / t)
    if t >= pts[-1][0]:
        return pts[-1][1] * math.sqrt(pts[-1][0] / t)
    for (t0, e0), (t1, e1) in zip(pts, pts[1:]):
        if t0 <= t <= t1:
            w = math.log(t / t0) / math.log(t1 / t0)
            return math.exp(math.log(e0) + w * (math.log(e1) - math.log(e0)))
    raise ValueError(t)


def main(out_dir):
    out = Path(out_dir)
    noise = json.loads((ROOT / "scenes/reference-noise.json").read_text())
    lines = ["| scene | preset | photonmap s (CPU/2) | wall s | load | photonmap RMSE raw / net | "
             "Mitsuba 3 RMSE at that time raw / net | ratio raw / net |",
             "|---|---|---|---|---|---|---|---|"]
    held_lines = []
    for path in sorted((out / "side-by-side").glob("*.csv")):
        scene = path.stem
        if scene.endswith("-photonmap"):  # accuracy_vs_time's own output, merged into <scene>.csv
            continue
        rows = load(path)
        pm = [r for r in rows if r["renderer"] == "photonmap"]
        mi = [r for r in rows if r["renderer"] == "mitsuba3"]
        fig, ax = plt.subplots(figsize=(7, 5))
        for rs, style, name in (([r for r in pm if r["config"] not in PRESETS], "o-", "photonmap (ladder)"),
                                ([r for r in pm if r["config"] in PRESETS], "D", "photonmap (presets)"),
                                (mi, "s-", "Mitsuba 3 path tracer (spp ladder)")):
            rs = sorted(rs, key=lambda r: r["cpu_s"])
            ax.plot([r["cpu_s"] / THREADS for r in rs], [r["rmse"] for r in rs], style, label=name)
            ax.plot([r["wall_s"] for r in rs], [r["rmse"] for r in rs], style[0], mfc="none", alpha=0.5,
                    label=name.split(" (")[0] + ", wall clock")
        for r in pm:
            if r["config"] in PRESETS:
                ax.annotate(PRESETS[r["config"]], (r["cpu_s"] / THREADS, r["rmse"]), textcoords="offset points",
                            xytext=(5, 5), fontsize=8)
        if scene in HELD:
            for rs, style, name in (([r for r in pm if r["config"] not in PRESETS], "o--", "photonmap (ladder), held regions"),
                                    ([r for r in pm if r["config"] in PRESETS], "D", "photonmap (presets), held regions"),
                                    (mi, "s--", "Mitsuba 3, held regions")):
                rs = sorted(rs, key=lambda r: r["cpu_s"])
                ax.plot([r["cpu_s"] / THREADS for r in rs], [held_rmse(scene, r) for r in rs], style, alpha=0.7,
                        mfc="none" if style == "D" else None, label=name)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("time on 2 cores, s (CPU s / 2; hollow: wall clock); 512x512")
        ax.set_ylabel("RMSE vs independent reference (linear RGB)")
        load_avg = sum(r["load1"] for r in rows) / len(rows)
        ax.set_title(f"{scene}: photonmap vs Mitsuba 3, same machine (load avg {load_avg:.1f})")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(out / f"{scene}_vs_mitsuba.png", dpi=110)
        plt.close(fig)
        mi_pts = [(r["cpu_s"] / THREADS, r["rmse"]) for r in mi]
        for r in sorted(pm, key=lambda r: r["cpu_s"]):
            if r["config"] not in PRESETS:
                continue
            t = r["cpu_s"] / THREADS
            e_mi = at_time(mi_pts, t)
            res = noise.get(scene, {}).get("residual_rmse", 0.0)
            n_pm, n_mi = net(r["rmse"], res), net(e_mi, res)
            lines.append(f"| {scene} | {PRESETS[r['config']]} | {t:.1f} | {r['wall_s']:.1f} | {r['load1']:.1f} | "
                         f"{r['rmse']:.4f} / {n_pm:.4f} | {e_mi:.4f} / {n_mi:.4f} | "
                         f"{e_mi / r['rmse']:.2f}× / {n_mi / n_pm:.2f}× |")
            if scene in HELD:
                h_mi = at_time([(m["cpu_s"] / THREADS, held_rmse(scene, m)) for m in mi], t)
                h_pm = held_rmse(scene, r)
                hn_pm, hn_mi = net(h_pm, res), net(h_mi, res)
                held_lines.append(f"| {scene} (held regions) | {PRESETS[r['config']]} | {t:.1f} | {r['wall_s']:.1f} | "
                                  f"{r['load1']:.1f} | {h_pm:.4f} / {hn_pm:.4f} | {h_mi:.4f} / {hn_mi:.4f} | "
                                  f"{h_mi / h_pm:.2f}× / {hn_mi / hn_pm:.2f}× |")
    text = "\n".join(lines + held_lines) + "\n"
    (out / "side_by_side.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "bench/results")

#!/usr/bin/env python3
"""Plots for the accuracy-vs-time benchmark: reads <dir>/cornell-glass.csv and
writes error_vs_time.png, error_vs_photons.png, phase_breakdown.png and a
markdown summary (pareto.md) into the same directory. Mitsuba 3's curve is the
one measured on this machine by bench/run_side_by_side.sh
(<dir>/side-by-side/cornell-glass.csv), when that file is there."""
import csv
import statistics
import sys
from collections import defaultdict
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

THREADS = 2
# The quality presets as pm::apply_quality sets them (adaptive sampling, so not
# rungs of the ladder): bench_grid's "quality" sweep.
PRESETS = {"preview": "quality=preview", "default": "quality=default", "final": "quality=final"}
# The one-knob sweeps vary the library's defaults, which are the default preset.
DEFAULTS = "quality=default"


def mitsuba_curve(out):
    """(CPU s / 2, RMSE) of Mitsuba 3 on cornell-glass from the side-by-side run, or []."""
    path = out / "side-by-side" / "cornell-glass.csv"
    if not path.exists():
        return []
    return sorted((float(r["cpu_s"]) / THREADS, float(r["rmse"])) for r in csv.DictReader(open(path))
                  if r["renderer"] == "mitsuba3")


def load(path):
    rows = list(csv.DictReader(open(path)))
    for r in rows:
        for k, v in r.items():
            try:
                r[k] = float(v)
            except ValueError:
                pass
        # Times on 2 dedicated cores: process CPU seconds / 2. The benchmark
        # shared its machine with other work, so wall clocks were inflated;
        # on a quiet machine wall = CPU / 2 within 5 % (README).
        if "cpu_build" in r:
            r["t_cold_total"] = r["t_load"] + (r["cpu_build"] + r["cpu_render"]) / THREADS
            r["t_render_wall"] = r["t_render"]
            r["t_render"] = r["cpu_render"] / THREADS
            # Scale each phase so the stacked bars add up to the CPU-based totals.
            b = r["t_build"] if r["t_build"] > 0 else 1.0
            rw = r["t_render_wall"] if r["t_render_wall"] > 0 else 1.0
            for k in ("t_global_trace", "t_global_kd", "t_irradiance", "t_caustic_trace", "t_caustic_kd"):
                r[k] *= (r["cpu_build"] / THREADS) / b
            for k in ("t_camera", "t_direct", "t_specular", "t_caustic", "t_indirect", "t_photons_view"):
                r[k] *= r["t_render"] / rw
    return rows


def by_config(rows):
    groups = defaultdict(list)
    for r in rows:
        groups[r["config"]].append(r)
    return groups


def mean(rs, key):
    return statistics.mean(r[key] for r in rs)


def spread(rs, key):
    return statistics.pstdev(r[key] for r in rs) if len(rs) > 1 else 0.0


def pareto(points):
    """points: (time, error, name); returns the non-dominated ones, by time."""
    front, best = [], float("inf")
    for t, e, n in sorted(points):
        if e < best:
            front.append((t, e, n))
            best = e
    return front


def main(out_dir):
    out = Path(out_dir)
    rows = load(out / "cornell-glass.csv")
    groups = by_config(rows)
    cold = [(mean(rs, "t_cold_total"), mean(rs, "rmse"), n) for n, rs in groups.items()]
    front = pareto(cold)

    # 1. error vs time, log-log, Pareto front and the peers' yardstick
    fig, ax = plt.subplots(figsize=(8, 6))
    sweeps = sorted({rs[0]["sweep"] for rs in groups.values()})
    for s in sweeps:
        pts = [(mean(rs, "t_cold_total"), mean(rs, "rmse"), spread(rs, "rmse")) for rs in groups.values()
               if rs[0]["sweep"] == s]
        ax.errorbar([p[0] for p in pts], [p[1] for p in pts], yerr=[p[2] for p in pts], fmt="o", ms=4,
                    label=f"photonmap: {s}", alpha=0.8)
    ax.plot([p[0] for p in front], [p[1] for p in front], "k-", lw=2, label="photonmap Pareto front (cold)")
    cached = pareto([(mean(rs, "t_render"), mean(rs, "rmse"), n) for n, rs in groups.items()])
    ax.plot([p[0] for p in cached], [p[1] for p in cached], "k--", lw=1.5, label="Pareto front, cached re-render")
    peer = mitsuba_curve(out)
    if peer:
        ax.plot([p[0] for p in peer], [p[1] for p in peer], "s:", ms=7,
                label="Mitsuba 3 path tracer (bench/run_side_by_side.sh, CPU s / 2)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("time on 2 cores, s (CPU s / 2; 512x512)")
    ax.set_ylabel("RMSE vs reference (linear RGB)")
    ax.set_title("Cornell box (glass): error vs time")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(out / "error_vs_time.png", dpi=110)

    # 2. error vs photon count: caustic region vs caustic photons, walls vs global photons
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, sweep, key, region, title in (
        (axes[0], "caustic_photons", "caustic_photons", "rmse_caustic", "caustic region vs caustic photons"),
        (axes[1], "global_photons", "global_photons", None, "indirect: walls vs global photons"),
    ):
        rs_list = [rs for rs in groups.values() if rs[0]["sweep"] == sweep]
        if DEFAULTS in groups:  # the default settings: the sweeps' centre point
            rs_list.append(groups[DEFAULTS])
        rs_list.sort(key=lambda rs: rs[0][key])
        xs = [rs[0][key] for rs in rs_list]
        if region:
            ax.errorbar(xs, [mean(rs, region) for rs in rs_list], yerr=[spread(rs, region) for rs in rs_list],
                        fmt="o-", label=region[5:])
        else:
            for reg in ("rmse_back_wall", "rmse_ceiling", "rmse_left_wall_red", "rmse_floor_front"):
                ax.errorbar(xs, [mean(rs, reg) for rs in rs_list], yerr=[spread(rs, reg) for rs in rs_list],
                            fmt="o-", label=reg[5:])
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("photons emitted")
        ax.set_ylabel("region RMSE")
        ax.set_title(title)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "error_vs_photons.png", dpi=110)

    # 3. time by phase, stacked, for the ladder and the presets
    phases = ["t_load", "t_global_trace", "t_global_kd", "t_irradiance", "t_caustic_trace", "t_caustic_kd",
              "t_camera", "t_direct", "t_specular", "t_caustic", "t_indirect", "t_photons_view"]
    names = [n for n, rs in groups.items() if rs[0]["sweep"] in ("ladder", "quality")]
    fig, ax = plt.subplots(figsize=(10, 5))
    bottom = [0.0] * len(names)
    for ph in phases:
        vals = [mean(groups[n], ph) for n in names]
        ax.bar(names, vals, bottom=bottom, label=ph[2:])
        bottom = [b + v for b, v in zip(bottom, vals)]
    ax.set_ylabel("seconds")
    ax.set_title("Time by phase (cold build + render; CPU s / 2)")
    ax.legend(fontsize=7, ncol=3)
    plt.setp(ax.get_xticklabels(), rotation=30, ha="right", fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "phase_breakdown.png", dpi=110)

    # A second scene of our own (spot + point light, glossy GGX metal, thin glass),
    # against a long photonmap render of itself: a self-convergence curve.
    sg = out / "spot-glossy.csv"
    if sg.exists():
        sgg = by_config(load(sg))
        pts = sorted((mean(rs, "t_cold_total"), mean(rs, "rmse"), n) for n, rs in sgg.items())
        fig, ax = plt.subplots(figsize=(6, 4.5))
        ax.plot([p[0] for p in pts], [p[1] for p in pts], "o-", label="spot-glossy, ladder (256x256)")
        cg = sorted((mean(rs, "t_cold_total") / 4, mean(rs, "rmse"), n) for n, rs in groups.items()
                    if rs[0]["sweep"] == "ladder")
        ax.plot([p[0] for p in cg], [p[1] for p in cg], "s--", alpha=0.6,
                label="cornell-glass, ladder (512x512, time / 4)")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("time on 2 cores, s")
        ax.set_ylabel("RMSE")
        ax.set_title("spot-glossy vs a long self-render (self-convergence)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(out / "spot_glossy_error_vs_time.png", dpi=110)
        with open(out / "spot-glossy.md", "w") as f:
            f.write("| rung | time s | RMSE vs self-reference |\n|---|---|---|\n")
            for t, e, n in pts:
                f.write(f"| {n} | {t:.2f} | {e:.4f} |\n")

    # Summary table
    with open(out / "pareto.md", "w") as f:
        f.write("| config | cold s | render alone s | RMSE (mean ± sd over seeds) | caustic RMSE |\n|---|---|---|---|---|\n")
        for t, e, n in front:
            rs = groups[n]
            sd = f" ± {spread(rs, 'rmse'):.4f}" if len(rs) > 1 else " (1 seed)"
            f.write(f"| {n} | {t:.1f} | {mean(rs, 't_render'):.1f} | {e:.4f}{sd} | "
                    f"{mean(rs, 'rmse_caustic'):.3f} |\n")
        f.write("\n| preset | cold s | render alone s | RMSE (mean ± sd) | seeds |\n|---|---|---|---|---|\n")
        for preset, rung in PRESETS.items():
            rs = groups.get(rung)
            if rs:
                f.write(f"| {preset} | {mean(rs, 't_cold_total'):.1f} | {mean(rs, 't_render'):.1f} | "
                        f"{mean(rs, 'rmse'):.4f} ± {spread(rs, 'rmse'):.4f} | {len(rs)} |\n")
    eff = out / "cornell-empty-effects.csv"
    if eff.exists():
        eg = by_config(load(eff))
        with open(out / "pareto.md", "a") as f:
            f.write("\n| cornell-empty | build s | render s | total s |\n|---|---|---|---|\n")
            for n, rs in eg.items():
                f.write(f"| {n} | {mean(rs, 'cpu_build') / THREADS:.2f} | {mean(rs, 't_render'):.2f} | "
                        f"{mean(rs, 't_cold_total'):.2f} |\n")
    # One-knob sweeps around the defaults (the default preset)
    with open(out / "sweeps.md", "w") as f:
        f.write("| knob = value | cold s | RMSE | caustic RMSE | back wall RMSE | floor RMSE |\n"
                "|---|---|---|---|---|---|\n")
        d = groups.get(DEFAULTS)
        rows_out = [(f"defaults ({DEFAULTS})", d)] if d else []
        rows_out += sorted(((n, rs) for n, rs in groups.items() if rs[0]["sweep"] not in ("ladder", "quality")),
                           key=lambda x: (x[1][0]["sweep"], x[1][0]["value"]))
        for n, rs in rows_out:
            f.write(f"| {n} | {mean(rs, 't_cold_total'):.1f} | {mean(rs, 'rmse'):.4f} | "
                    f"{mean(rs, 'rmse_caustic'):.3f} | {mean(rs, 'rmse_back_wall'):.4f} | "
                    f"{mean(rs, 'rmse_floor_front'):.4f} |\n")
    print((out / "pareto.md").read_text())
    print((out / "sweeps.md").read_text())


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "bench/results")

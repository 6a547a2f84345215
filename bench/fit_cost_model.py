#!/usr/bin/env python3
"""Fits the cost model's constants (libphotonmap/src/cost/cost_fit.hpp) to
bench/cost_grid runs, reports each prediction against its measurement and
plots cost against the work for docs/cost-model.md.

    fit_cost_model.py GRID.json [GRID.json ...] [--header cost_fit.hpp]
                      [--report fit.json] [--plots DIR]

With --header the constants are written there; without it the fit is only
reported. The report holds every run's measured and fitted figures and,
per quantity, the ratio bounds that cost_bounds() states.
Needs numpy (and matplotlib for --plots).
"""
from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np

FIT_THREADS = 2.0
# The BVH depth term is fit over [0, LAMBDA_MAX]; the triangle ladder alone puts it near 0.
LAMBDA_MAX = float(__import__("os").environ.get("PM_FIT_LAMBDA_MAX", "0.3"))


def n_log_n(n):
    return n * math.log2(n) if n > 1 else 0.0


def depth(triangles, lam):
    return 1.0 + lam * math.log2(max(1.0, triangles / 1000.0))


def nnls(a, b):
    """Least squares with non-negative coefficients (active-set, small problems)."""
    a = np.asarray(a, float)
    b = np.asarray(b, float)
    free = list(range(a.shape[1]))
    while True:
        x = np.zeros(a.shape[1])
        sol, *_ = np.linalg.lstsq(a[:, free], b, rcond=None)
        x[free] = sol
        neg = [i for i in free if x[i] < 0]
        if not neg:
            return x
        free.remove(min(neg, key=lambda i: x[i]))


def build_features(run, lam):
    p = run["profile"]
    eg = run["global_photons"] if p["global_map"] else 0.0
    ec = run["caustic_photons"] if p["caustic_map"] else 0.0
    sg = eg * p["global_stored_per_emitted"]
    sc = ec * p["caustic_stored_per_emitted"]
    stride = 4.0
    d = depth(p["triangles"], lam)
    return [1.0,
            FIT_THREADS / 2.0 * d * (eg + ec),
            FIT_THREADS / 2.0 * d * (sg + sc),
            FIT_THREADS / 2.0 * (n_log_n(sg) + n_log_n(sc) + n_log_n(sg / stride)),
            FIT_THREADS / 2.0 * sg / stride], sg, sc


def fit_builds(builds, lam):
    best = None
    for lam in [lam]:
        rows, y = [], []
        for r in builds:
            f, _, _ = build_features(r, lam)
            w = 1.0 / r["seconds"]
            rows.append([v * w for v in f])
            y.append(1.0)
        x = nnls(rows, y)
        pred = [float(np.dot(build_features(r, lam)[0], x)) for r in builds]
        err = sum(math.log(p / r["seconds"]) ** 2 for p, r in zip(pred, builds))
        if best is None or err < best[0]:
            best = (err, lam, x)
    _, lam, x = best
    # Bytes: map bytes per stored photon, then the peak's extra per traced photon.
    rows, y = [], []
    for r in builds:
        _, sg, sc = build_features(r, lam)
        w = 1.0 / r["map_bytes"]
        rows.append([w, sg * w, sc * w])
        y.append(1.0)
    b = nnls(rows, y)
    extra = []
    for r in builds:
        _, sg, sc = build_features(r, lam)
        m = b[0] + b[1] * sg + b[2] * sc
        if max(sg, sc) > 1e5:
            extra.append((r["peak_bytes"] - m) / max(sg, sc))
    peak_per = float(np.percentile(extra, 75)) if extra else 96.0
    return {"kRayLogTriangles": lam, "kBuildFixed": x[0], "kTraceEmitted": x[1], "kTraceStored": x[2],
            "kTreeNLogN": x[3], "kIrradianceQuery": x[4], "kMapBytesFixed": b[0], "kMapBytesGlobal": b[1],
            "kMapBytesCaustic": b[2], "kPeakBytesPerTraced": max(0.0, peak_per)}


def predict_build(c, run):
    f, sg, sc = build_features(run, c["kRayLogTriangles"])
    seconds = float(np.dot(f, [c["kBuildFixed"], c["kTraceEmitted"], c["kTraceStored"], c["kTreeNLogN"],
                               c["kIrradianceQuery"]]))
    maps = c["kMapBytesFixed"] + c["kMapBytesGlobal"] * sg + c["kMapBytesCaustic"] * sc
    return seconds, maps + c["kPeakBytesPerTraced"] * max(sg, sc), maps


PRESETS = {"preview": (1, 5, 2), "default": (1, 17, 4), "final": (4, 40, 8)}  # spp, max_spp, gather rays
ADAPTIVE_ERROR = {"preview": 0.04, "default": 0.02, "final": 0.01}


def refined_share(c, quality):
    """The share of pixels the adaptive pass refines, as a power of its threshold."""
    return min(1.0, c["kRefinedShare"] * (0.02 / ADAPTIVE_ERROR[quality]) ** c["kRefinedExponent"])
PHOTONS = {"preview": 50_000, "default": 200_000, "final": 500_000}


def frame_inputs(run):
    spp, max_spp, _ = PRESETS[run["quality"]]
    return spp, max_spp, run["width"] * run["height"]


def frame_samples(run, share):
    spp, max_spp, px = frame_inputs(run)
    return px * (spp + share(run["quality"]) * max(0, max_spp - spp))


def frame_features(run, share, lam):
    p = run["profile"]
    _, _, gs = PRESETS[run["quality"]]
    d = depth(p["triangles"], lam)
    n = FIT_THREADS / 2.0 * frame_samples(run, share) * d
    glossy_samples = 4.0  # RenderSettings default; the presets leave it
    seen = max(0.0, 1.0 - p.get("camera_miss", 0.0))
    env = 1.0 if p.get("environment") else 0.0
    return [1.0, n * seen, n * p.get("camera_glossy", 0.0) * glossy_samples / 4.0,
            n * p.get("camera_specular", 0.0), n * seen * max(0, p["lights"] - 1), n * env]


def fit_frames(frames):
    xs, ys = [], []
    for r in frames:
        spp, max_spp, _ = frame_inputs(r)
        if max_spp > spp:
            sh = (r["cached"]["mean_spp"] - spp) / (max_spp - spp)
            if sh > 0:
                xs.append(math.log(0.02 / ADAPTIVE_ERROR[r["quality"]]))
                ys.append(math.log(sh))
    slope, intercept = np.polyfit(xs, ys, 1)
    refine = {"kRefinedShare": float(math.exp(intercept)), "kRefinedExponent": float(slope)}
    share = lambda q: refined_share(refine, q)
    best = None
    for lam in np.linspace(0.0, LAMBDA_MAX, 31):
        rows = [[v / r["cached"]["seconds"] for v in frame_features(r, share, lam)] for r in frames]
        x = nnls(rows, [1.0] * len(rows))
        err = sum(math.log(max(1e-9, float(np.dot(frame_features(r, share, lam), x))) / r["cached"]["seconds"]) ** 2
                  for r in frames)
        if best is None or err < best[0]:
            best = (err, lam, x)
    _, lam, x = best
    cold_rows, cold_y = [], []
    for r in frames:
        d = depth(r["profile"]["triangles"], lam)
        sg = PHOTONS[r["quality"]] * r["profile"]["global_stored_per_emitted"]
        cold_rows.append([d * sg / max(1e-9, r["cold"]["seconds"])])
        cold_y.append(max(0.0, r["cold"]["seconds"] - r["cached"]["seconds"]) / r["cold"]["seconds"])
    fill = nnls(cold_rows, cold_y)[0]
    # RMSE against the converged image (net of the reference's residual): noise / spp_eff + the maps' share.
    rrows = []
    for r in frames:
        if "rmse_net" not in r:
            continue
        spp, max_spp, _ = frame_inputs(r)
        s = spp + share(r["quality"]) * max(0, max_spp - spp)
        w = 1.0 / r["rmse_net"] ** 2
        rrows.append([w / s, w])
    rm = nnls(rrows, [1.0] * len(rrows)) if rrows else [5e-4, 2e-4]
    s0 = max(x[1], 1e-12)
    return {"kRayLogTriangles": lam, **refine, "kFrameFixed": x[0], "kSampleSeconds": s0,
            "kSampleGloss": x[2] / s0, "kSampleSpecular": x[3] / s0, "kSampleLight": x[4] / s0,
            "kSampleEnvironment": x[5] / s0, "kRecordFill": fill,
            "kRmseNoise": rm[0], "kRmseMaps": rm[1]}


def predict_frame(c, run):
    f = frame_features(run, lambda q: refined_share(c, q), c["kRayLogTriangles"])
    s0 = c["kSampleSeconds"]
    seconds = float(np.dot(f, [c["kFrameFixed"], s0, s0 * c["kSampleGloss"], s0 * c["kSampleSpecular"],
                               s0 * c["kSampleLight"], s0 * c["kSampleEnvironment"]]))
    spp, max_spp, _ = frame_inputs(run)
    d = depth(run["profile"]["triangles"], c["kRayLogTriangles"])
    sg = PHOTONS[run["quality"]] * run["profile"]["global_stored_per_emitted"]
    cold = seconds + c["kRecordFill"] * d * sg
    s = spp + refined_share(c, run["quality"]) * max(0, max_spp - spp)
    rmse = math.sqrt(c["kRmseNoise"] / s + c["kRmseMaps"])
    return seconds, cold, rmse


def bound(pairs):
    ratios = [m / p for p, m in pairs if p > 0 and m > 0]
    if not ratios:
        return 2.0
    worst = max(max(r, 1.0 / r) for r in ratios)
    return math.ceil(worst * 20.0) / 20.0


def write_header(path, c, sources):
    lines = ["#pragma once",
             "// Constants of the cost model (cost_model.cpp), fit by bench/fit_cost_model.py",
             "// to bench/cost_grid runs on the reference machine (2 cores): " + ", ".join(sources) + ".",
             "// docs/cost-model.md shows the fit; regenerate with the command there.",
             "namespace pm::detail::fit {",
             f"constexpr double kFitThreads = {FIT_THREADS:g};"]
    for k in ["kRayLogTriangles", "kTraceEmitted", "kTraceStored", "kTreeNLogN", "kIrradianceQuery", "kBuildFixed",
              "kMapBytesFixed", "kMapBytesGlobal", "kMapBytesCaustic", "kPeakBytesPerTraced", "kRefinedShare", "kRefinedExponent",
              "kSampleSeconds", "kSampleGloss", "kSampleSpecular", "kSampleLight", "kSampleEnvironment", "kFrameFixed", "kRecordFill", "kRmseNoise", "kRmseMaps",
              "kBoundBuildSeconds", "kBoundBuildBytes", "kBoundFrameSeconds", "kBoundRmse"]:
        lines.append(f"constexpr double {k} = {c[k]:.6g};")
    lines.append("} // namespace pm::detail::fit")
    Path(path).write_text("\n".join(lines) + "\n")


def plot(report, out_dir):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    builds = report["builds"]
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    for scene in sorted({b["scene"] for b in builds}):
        rs = sorted((b for b in builds if b["scene"] == scene and b["triangles"] < 50_000),
                    key=lambda b: b["emitted"])
        if len(rs) < 2:
            continue
        x = [b["emitted"] for b in rs]
        name = Path(scene).stem
        line, = ax[0].loglog(x, [b["seconds"] for b in rs], "o", label=f"{name} measured")
        ax[0].loglog(x, [b["fit_seconds"] for b in rs], "-", color=line.get_color(), label=f"{name} model")
        ax[1].loglog(x, [b["peak_bytes"] / 2**20 for b in rs], "o", color=line.get_color(), label=f"{name} peak")
        ax[1].loglog(x, [b["fit_peak_bytes"] / 2**20 for b in rs], "-", color=line.get_color())
        ax[1].loglog(x, [b["map_bytes"] / 2**20 for b in rs], "s", mfc="none", color=line.get_color(),
                     label=f"{name} maps kept")
        ax[1].loglog(x, [b["fit_map_bytes"] / 2**20 for b in rs], ":", color=line.get_color())
    ax[0].set(xlabel="photons emitted (global + caustic)", ylabel="build seconds (2 threads)",
              title="Photon map build time")
    ax[1].set(xlabel="photons emitted (global + caustic)", ylabel="MiB", title="Build peak and map bytes")
    for a in ax:
        a.grid(True, which="both", alpha=0.3)
        a.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "cost-build.png", dpi=110)
    plt.close(fig)

    frames = report["frames"]
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    for (scene, q) in sorted({(f["scene"], f["quality"]) for f in frames if f["triangles"] < 50_000}):
        rs = sorted((f for f in frames if f["scene"] == scene and f["quality"] == q), key=lambda f: f["pixels"])
        by_px = {}
        for f in rs:
            by_px.setdefault(f["pixels"], f)  # one run per size
        rs = sorted(by_px.values(), key=lambda f: f["pixels"])
        if len(rs) < 3:
            continue
        x = [f["pixels"] for f in rs]
        label = f"{Path(scene).stem} {q}"
        line, = ax[0].loglog(x, [f["cached_seconds"] for f in rs], "o", label=f"{label} cached")
        ax[0].loglog(x, [f["fit_seconds"] for f in rs], "-", color=line.get_color())
        ax[0].loglog(x, [f["cold_seconds"] for f in rs], "^", mfc="none", color=line.get_color(), label=f"{label} cold")
        ax[0].loglog(x, [f["fit_cold_seconds"] for f in rs], ":", color=line.get_color())
    ax[0].set(xlabel="pixels", ylabel="frame seconds (2 threads)", title="Frame time against pixels")
    tri = sorted((f for f in frames if f["quality"] == "default" and f["pixels"] == 256 * 256
                  and "cornell-sphere" in f["scene"]), key=lambda f: f["triangles"])
    if tri:
        x = [f["triangles"] for f in tri]
        ax[1].semilogx(x, [f["cached_seconds"] for f in tri], "o", label="cached measured")
        ax[1].semilogx(x, [f["fit_seconds"] for f in tri], "-", label="cached model")
        ax[1].semilogx(x, [f["cold_seconds"] for f in tri], "^", label="cold measured")
        ax[1].semilogx(x, [f["fit_cold_seconds"] for f in tri], ":", label="cold model")
    ax[1].set(xlabel="triangles (Cornell box + a sphere of N)", ylabel="256^2 default frame seconds",
              title="Frame time against triangles")
    for a in ax:
        a.grid(True, which="both", alpha=0.3)
        a.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "cost-frame.png", dpi=110)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("grids", nargs="+")
    ap.add_argument("--header")
    ap.add_argument("--report")
    ap.add_argument("--plots")
    args = ap.parse_args()
    builds, frames, loads = [], [], []
    for g in args.grids:
        d = json.loads(Path(g).read_text())
        builds += d["builds"]
        frames += d["frames"]
        loads += [d.get("load_start", 0.0), d.get("load_end", 0.0)]
    c = fit_frames(frames)
    c.update(fit_builds(builds, c["kRayLogTriangles"]))
    report = {"sources": [Path(g).name for g in args.grids], "load": [min(loads), max(loads)], "constants": c,
              "builds": [], "frames": []}
    bs, bb, mb, fs, fc, fr = [], [], [], [], [], []
    for r in builds:
        s, peak, maps = predict_build(c, r)
        bs.append((s, r["seconds"]))
        bb.append((peak, r["peak_bytes"]))
        mb.append((maps, r["map_bytes"]))
        report["builds"].append({"scene": r["scene"], "triangles": r["profile"]["triangles"],
                                 "emitted": (r["global_photons"] if r["profile"]["global_map"] else 0) +
                                            (r["caustic_photons"] if r["profile"]["caustic_map"] else 0),
                                 "global_photons": r["global_photons"], "caustic_photons": r["caustic_photons"],
                                 "seconds": r["seconds"], "fit_seconds": s, "peak_bytes": r["peak_bytes"],
                                 "fit_peak_bytes": peak, "map_bytes": r["map_bytes"], "fit_map_bytes": maps})
    for r in frames:
        s, cold, rmse = predict_frame(c, r)
        fs.append((s, r["cached"]["seconds"]))
        fc.append((cold, r["cold"]["seconds"]))
        row = {"scene": r["scene"], "quality": r["quality"], "pixels": r["width"] * r["height"],
               "triangles": r["profile"]["triangles"], "cached_seconds": r["cached"]["seconds"], "fit_seconds": s,
               "cold_seconds": r["cold"]["seconds"], "fit_cold_seconds": cold,
               "mean_spp": r["cached"]["mean_spp"], "error_estimate": r["cached"]["error"]["rmse"]}
        if "rmse_net" in r:
            fr.append((rmse, r["rmse_net"]))
            row.update({"rmse_net": r["rmse_net"], "rmse_raw": r["rmse_raw"], "fit_rmse": rmse})
        report["frames"].append(row)
    c["kBoundBuildSeconds"] = bound(bs)
    c["kBoundBuildBytes"] = bound(bb + mb)
    c["kBoundFrameSeconds"] = bound(fs + fc)
    c["kBoundRmse"] = bound(fr)
    report["bounds"] = {"build_seconds": c["kBoundBuildSeconds"], "build_bytes": c["kBoundBuildBytes"],
                        "frame_seconds": c["kBoundFrameSeconds"], "rmse": c["kBoundRmse"]}

    def median_ratio(pairs):
        r = [m / p for p, m in pairs if p > 0]
        return float(np.median(r)) if r else None

    report["median_ratio"] = {"build_seconds": median_ratio(bs), "build_peak_bytes": median_ratio(bb),
                              "map_bytes": median_ratio(mb), "frame_seconds": median_ratio(fs),
                              "cold_frame_seconds": median_ratio(fc), "rmse": median_ratio(fr)}
    # Calibrated as photonmapd does it: a scene's later frames scaled by what
    # its first frame measured against the model (here: each scene and
    # quality's smallest frame calibrates its larger ones).
    calibrated = []
    groups = {}
    for row in report["frames"]:
        groups.setdefault((row["scene"], row["quality"]), []).append(row)
    for rows in groups.values():
        rows.sort(key=lambda r: r["pixels"])
        if len(rows) < 2:
            continue
        k = rows[0]["cached_seconds"] / rows[0]["fit_seconds"]
        calibrated += [(r["fit_seconds"] * k, r["cached_seconds"]) for r in rows[1:]]
    report["calibrated_frame_bound"] = bound(calibrated)
    report["calibrated_frame_median_ratio"] = median_ratio(calibrated)
    print(json.dumps({"constants": c, "bounds": report["bounds"], "median_ratio": report["median_ratio"],
                      "calibrated_frame_bound": report["calibrated_frame_bound"]}, indent=1))
    if args.header:
        write_header(args.header, c, report["sources"])
    if args.report:
        Path(args.report).write_text(json.dumps(report, indent=1) + "\n")
    if args.plots:
        plot(report, args.plots)


if __name__ == "__main__":
    main()

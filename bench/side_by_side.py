#!/usr/bin/env python3
"""Accuracy vs time, photonmap and Mitsuba 3 side by side on this machine.

For each scene with an independent reference: Mitsuba 3 (scalar_rgb, path
tracer with NEE + MIS, 32 bounces; the scene translated from the same glTF by
scripts/mitsuba_scene.py) at a ladder of spp, and photonmap at its quality
ladder and its three quality presets (bench/accuracy_vs_time),
both at 512x512 on the same threads, one after the other. Writes
<out>/side-by-side/<scene>.csv with one row per run: renderer, config, wall
seconds, CPU seconds, the load average when it ran, whole-image RMSE and RMSE
per region of regions.json. bench/plot_side_by_side.py draws the plots.

  python3 bench/side_by_side.py [--scenes a,b] [--mitsuba-spp 4,16,...] [--rungs 0,1,...]
                                [--renderers photonmap,mitsuba3] [--out bench/results]
Needs `pip install mitsuba==3.9.1` and a build with bench/accuracy_vs_time."""
import argparse
import csv
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "scripts"))

SCENES = ["cornell-glass", "cornell-glossy", "cornell-plastic", "cornell-submerged"]
PRESETS = ["preview", "default", "final"]


def regions(scene):
    return json.loads((ROOT / "scenes" / scene / "regions.json").read_text())[scene]


def rmse(a, b, r=None):
    if r is not None:
        x0, y0, x1, y1 = r
        a, b = a[y0:y1, x0:x1], b[y0:y1, x0:x1]
    return float(np.sqrt(np.mean((a.astype(np.float64) - b) ** 2)))


def run_mitsuba(scene, spp_list, threads, rows, reference):
    import drjit as dr
    import mitsuba as mi
    from mitsuba_scene import scene_dict
    mi.set_variant("scalar_rgb")
    dr.set_thread_count(threads)
    gltf = ROOT / "scenes" / scene / f"{scene}.gltf"
    d = scene_dict(gltf, 512, 512, 1)  # translation (and the plastic calibration) outside the timing
    for spp in spp_list:
        d["camera"]["sampler"]["sample_count"] = spp
        load = os.getloadavg()[0]
        t0, c0 = time.perf_counter(), time.process_time()
        img = np.array(mi.render(mi.load_dict(d), spp=spp, seed=spp), dtype=np.float32)[:, :, :3]
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        row = {"scene": scene, "renderer": "mitsuba3", "config": f"spp={spp}", "spp": spp, "wall_s": wall,
               "cpu_s": cpu, "load1": load, "rmse": rmse(img, reference)}
        row |= {f"rmse_{n}": rmse(img, reference, r) for n, r in regions(scene).items()}
        rows.append(row)
        print(f"{scene:16s} mitsuba  spp {spp:4d}  wall {wall:7.2f} s  cpu {cpu:7.2f} s  load {load:5.2f}  "
              f"rmse {row['rmse']:.4f}", flush=True)


def run_photonmap(scene, build, threads, rows, work, rungs):
    csv_path = work / f"{scene}-photonmap.csv"
    csv_path.unlink(missing_ok=True)
    load = os.getloadavg()[0]
    subprocess.run([str(build / "bench" / "accuracy_vs_time"), "--scene", str(ROOT / "scenes" / scene / f"{scene}.gltf"),
                    "--reference", str(ROOT / "scenes" / scene / "reference.exr"),
                    "--regions", str(ROOT / "scenes" / scene / "regions.json"), "--grid", "full",
                    "--sweeps", "ladder,quality", "--seeds", "1",
                    "--configs", ",".join([f"ladder={r}" for r in rungs] + [f"quality={q}" for q in PRESETS]), "--threads", str(threads), "--out", str(csv_path)],
                   check=True)
    for r in csv.DictReader(open(csv_path)):
        row = {"scene": scene, "renderer": "photonmap", "config": r["config"], "spp": int(r["spp"]),
               "wall_s": float(r["t_cold_total"]), "cpu_s": float(r["cpu_build"]) + float(r["cpu_render"]),
               "load1": load, "rmse": float(r["rmse"])}
        row |= {k: float(v) for k, v in r.items() if k.startswith("rmse_")}
        rows.append(row)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenes", default=",".join(SCENES))
    ap.add_argument("--mitsuba-spp", default="4,8,16,32,64,128,256")
    ap.add_argument("--rungs", default="0,1,2,3,4,5,6", help="photonmap ladder rungs (the presets always run)")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--renderers", default="photonmap,mitsuba3", help="which to (re)run; the other's rows are kept")
    ap.add_argument("--build", default=str(ROOT / "build"))
    ap.add_argument("--out", default=str(ROOT / "bench" / "results"))
    a = ap.parse_args()
    import mitsuba as mi
    mi.set_variant("scalar_rgb")
    out = Path(a.out) / "side-by-side"
    out.mkdir(parents=True, exist_ok=True)
    for scene in a.scenes.split(","):
        reference = np.array(mi.Bitmap(str(ROOT / "scenes" / scene / "reference.exr")), dtype=np.float32)[:, :, :3]
        # Rows of a renderer not rerun now are kept from the last run (--renderers mitsuba3 or photonmap).
        rows = [r for r in (csv.DictReader(open(out / f"{scene}.csv")) if (out / f"{scene}.csv").exists() else [])
                if r["renderer"] not in a.renderers.split(",")]
        if "photonmap" in a.renderers:
            run_photonmap(scene, Path(a.build), a.threads, rows, out, a.rungs.split(","))
        if "mitsuba3" in a.renderers:
            run_mitsuba(scene, [int(s) for s in a.mitsuba_spp.split(",")], a.threads, rows, reference)
        keys = list(dict.fromkeys(k for r in rows for k in r))
        with open(out / f"{scene}.csv", "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=keys)
            w.writeheader()
            w.writerows(rows)
        print(f"wrote {out / (scene + '.csv')}", flush=True)


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Makes an independent reference for one of our glTF scenes with Mitsuba 3:
two independent halves (odd and even seeds of --runs runs of --spp each), their mean as
reference.exr (+ reference.png, sRGB, clamped), and the residual noise of
that mean measured from the halves (scripts/reference_halves.py).
Optionally a cheaper render with a second dielectric model (--sensitivity)
to find the regions where Mitsuba's model choice for glTF dielectrics does
not matter (scenes/cornell-plastic/README.md). Writes reference.json with
everything measured. Halves already rendered are reused (resumable).

  nice -n 19 scripts/mitsuba_reference.py scenes/cornell-plastic/cornell-plastic.gltf \\
      --spp 512 --runs 3 --out-dir scenes/cornell-plastic --work /tmp/cornell-plastic-ref \\
      --sensitivity principled:256:256"""
import argparse
import json
import os
import sys
from pathlib import Path

import mitsuba as mi
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from mitsuba_render import render, write_exr  # noqa: E402
from reference_halves import combine_runs, srgb8  # noqa: E402


def load_or_render(path, meta_path, **kw):
    if path.exists() and meta_path.exists():
        return np.array(mi.Bitmap(str(path)))[:, :, :3], json.loads(meta_path.read_text())
    img, wall, cpu = render(**kw)
    write_exr(path, img)
    meta = {k: v for k, v in kw.items() if k != "workdir"} | {"wall_s": wall, "cpu_s": cpu}
    meta_path.write_text(json.dumps(meta))
    print(json.dumps(meta), flush=True)
    return img, meta


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("scene")
    ap.add_argument("--spp", type=int, required=True, help="samples per pixel of each run")
    ap.add_argument("--runs", type=int, default=2, help="runs of --spp (seeds 1..runs; odd seeds = half A, even = B)")
    ap.add_argument("--width", type=int, default=512)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--dielectric-model", default="lambert_spec")
    ap.add_argument("--sensitivity", default="", help="MODEL:SPP:WIDTH, a second render with another model")
    ap.add_argument("--out-dir", required=True)
    ap.add_argument("--work", required=True, help="directory for the halves (resumable)")
    a = ap.parse_args()
    mi.set_variant("scalar_rgb")
    work, out = Path(a.work), Path(a.out_dir)
    work.mkdir(parents=True, exist_ok=True)
    out.mkdir(parents=True, exist_ok=True)
    common = dict(gltf=a.scene, spp=a.spp, width=a.width, threads=a.threads, dielectric_model=a.dielectric_model,
                  workdir=str(work))
    runs = [load_or_render(work / f"half{s}.exr", work / f"half{s}.json", seed=s, **common)
            for s in range(1, a.runs + 1)]
    ref, halves = combine_runs([img for img, _ in runs])
    write_exr(out / "reference.exr", ref)
    mi.Bitmap(srgb8(ref)).write(str(out / "reference.png"))
    summary = {"renderer": f"Mitsuba {mi.__version__} scalar_rgb, path tracer (NEE + MIS), max_depth 33",
               "dielectric_model": a.dielectric_model, "spp_total": a.runs * a.spp, "width": a.width,
               "wall_s": [m["wall_s"] for _, m in runs], "cpu_s": [m["cpu_s"] for _, m in runs]} | halves | {
                   "load": os.getloadavg()}
    if a.sensitivity:
        model, spp, width = a.sensitivity.split(":")
        img, meta = load_or_render(work / f"sens_{model}.exr", work / f"sens_{model}.json", gltf=a.scene,
                                   spp=int(spp), width=int(width), threads=a.threads, dielectric_model=model,
                                   seed=3, workdir=str(work))
        summary["sensitivity"] = {"model": model, "spp": int(spp), "width": int(width), "exr": str(work / f"sens_{model}.exr"),
                                  "wall_s": meta["wall_s"]}
    (out / "reference.json").write_text(json.dumps(summary, indent=1) + "\n")
    print(json.dumps(summary, indent=1))


if __name__ == "__main__":
    main()

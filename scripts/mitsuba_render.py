#!/usr/bin/env python3
"""Renders one of our glTF scenes with Mitsuba 3 (scalar_rgb, path tracer with
next-event estimation and MIS, 32 bounces) and writes a linear EXR; prints
one JSON line: spp, seed, wall seconds, CPU seconds, threads.

  scripts/mitsuba_render.py SCENE.gltf --spp N [--seed S] [--width W] [--threads T]
                            [--dielectric-model lambert_spec|principled] --out OUT.exr
Needs `pip install mitsuba==3.9.1`."""
import argparse
import json
import sys
import time
from pathlib import Path

import drjit as dr
import mitsuba as mi

sys.path.insert(0, str(Path(__file__).resolve().parent))
from mitsuba_scene import scene_dict  # noqa: E402


def render(gltf, spp, seed=0, width=512, threads=2, dielectric_model="lambert_spec", workdir=None):
    """(numpy HxWx3 float32 linear RGB, wall s, cpu s)"""
    import numpy as np
    dr.set_thread_count(threads)
    scene = mi.load_dict(scene_dict(gltf, width, width, spp, seed=seed, dielectric_model=dielectric_model,
                                    workdir=workdir))
    t0, c0 = time.perf_counter(), time.process_time()
    img = mi.render(scene, spp=spp, seed=seed)
    img = np.array(img, dtype=np.float32)[:, :, :3]
    return img, time.perf_counter() - t0, time.process_time() - c0


def write_exr(path, img):
    mi.Bitmap(img, mi.Bitmap.PixelFormat.RGB).write(str(path))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("scene")
    ap.add_argument("--spp", type=int, required=True)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--width", type=int, default=512)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--dielectric-model", default="lambert_spec", choices=["lambert_spec", "principled", "roughplastic"])
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    mi.set_variant("scalar_rgb")
    img, wall, cpu = render(a.scene, a.spp, a.seed, a.width, a.threads, a.dielectric_model)
    write_exr(a.out, img)
    print(json.dumps({"scene": a.scene, "spp": a.spp, "seed": a.seed, "width": a.width, "threads": a.threads,
                      "wall_s": round(wall, 3), "cpu_s": round(cpu, 3), "out": a.out}), flush=True)


if __name__ == "__main__":
    main()

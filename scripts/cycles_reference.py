#!/usr/bin/env python3
"""Makes an independent reference for one of our glTF scenes with Blender
Cycles, through the peer scripts in ../shared/peers/cycles (their README:
setup.sh makes a Python 3.13 venv with bpy, numpy and OpenEXR; run this with
that venv's python). --runs runs of --spp each (seeds 1..runs), rendered one
after the other by cycles_render.py and kept in --work (resumable: a run
already there is reused; --runs can grow later). Half A = odd seeds, half B =
even seeds; reference.exr is the mean of all runs (+ reference.png, sRGB,
clamped) and the residual noise of that mean is measured from the halves
(scripts/reference_halves.py).
Writes reference.json with every run's wall and CPU seconds and load.

  PY=${TMPDIR:-/tmp}/cycles-venv/bin/python
  nice -n 19 $PY scripts/cycles_reference.py scenes/cornell-submerged/cornell-submerged.gltf \\
      --spp 256 --runs 4 --out-dir scenes/cornell-submerged --work /tmp/cornell-submerged-cycles"""
import argparse
import json
import os
import re
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from reference_halves import combine_runs, srgb8  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
DEFAULT_PEER = ROOT.parent / "shared" / "peers" / "cycles"


def read_exr(path):
    import OpenEXR
    with OpenEXR.File(str(path)) as f:
        ch = f.channels()
        key = "RGB" if "RGB" in ch else "RGBA"
        return np.array(ch[key].pixels, np.float64)[..., :3]


def write_exr(path, img):
    import OpenEXR
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    with OpenEXR.File(header, {"RGB": np.ascontiguousarray(img, dtype=np.float32)}) as f:
        f.write(str(path))


def write_png(path, img):
    sys.path.insert(0, str(DEFAULT_PEER))
    from cycles_compare import write_png as peer_write_png
    peer_write_png(str(path), srgb8(img))


def render_run(a, seed, work):
    exr, meta_path = work / f"run{seed}.exr", work / f"run{seed}.json"
    if exr.exists() and meta_path.exists():
        return read_exr(exr), json.loads(meta_path.read_text())
    tmp = work / f"run{seed}.tmp.exr"
    cmd = [sys.executable, str(Path(a.peer) / "cycles_render.py"), a.scene, str(tmp), "--width", str(a.width),
           "--height", str(a.width), "--spp", str(a.spp), "--threads", str(a.threads), "--seed", str(seed)]
    load0 = os.getloadavg()[0]
    c0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    wall = time.perf_counter() - t0
    c1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    tmp.rename(exr)
    m = re.search(r"render wall time \(sync \+ BVH \+ path tracing\): ([0-9.]+) s", out)
    meta = {"seed": seed, "spp": a.spp, "width": a.width, "threads": a.threads, "process_wall_s": wall,
            "render_wall_s": float(m.group(1)) if m else None,
            "cpu_s": (c1.ru_utime - c0.ru_utime) + (c1.ru_stime - c0.ru_stime), "load1": load0}
    meta_path.write_text(json.dumps(meta))
    print(json.dumps(meta), flush=True)
    return read_exr(exr), meta


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("scene")
    ap.add_argument("--spp", type=int, required=True, help="samples per pixel of each run")
    ap.add_argument("--runs", type=int, default=2, help="runs of --spp (seeds 1..runs; odd = half A, even = B)")
    ap.add_argument("--width", type=int, default=512)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--peer", default=str(DEFAULT_PEER), help="the directory of cycles_render.py")
    ap.add_argument("--out-dir", required=True)
    ap.add_argument("--work", required=True, help="directory for the runs (resumable)")
    a = ap.parse_args()
    work, out = Path(a.work), Path(a.out_dir)
    work.mkdir(parents=True, exist_ok=True)
    out.mkdir(parents=True, exist_ok=True)
    runs = [render_run(a, s, work) for s in range(1, a.runs + 1)]
    ref, halves = combine_runs([img for img, _ in runs])
    write_exr(out / "reference.exr", ref)
    write_png(out / "reference.png", ref)
    from importlib.metadata import version
    summary = {"renderer": f"Blender {version('bpy')} Cycles (CPU), unidirectional path tracing "
                           "with NEE + MIS, 64 bounces, via shared/peers/cycles/cycles_render.py",
               "spp_total": a.runs * a.spp, "width": a.width, "seeds": list(range(1, a.runs + 1)),
               "render_wall_s": [m["render_wall_s"] for _, m in runs], "cpu_s": [m["cpu_s"] for _, m in runs],
               "load1": [m["load1"] for _, m in runs]} | halves
    (out / "reference.json").write_text(json.dumps(summary, indent=1) + "\n")
    print(json.dumps(summary, indent=1))


if __name__ == "__main__":
    main()

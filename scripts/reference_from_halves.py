#!/usr/bin/env python3
"""Makes a scene's reference.exr from two independent half images — two
runs of one renderer, or two renderers (the way cornell-glass's reference
is the mean of Mitsuba 3 and LuxCore): their equal-weight mean, with
reference.png (sRGB, clamped) and reference.json. For independent, unbiased
halves A and B the mean's error (e_A + e_B) / 2 has variance E[(A - B)^2] / 4
whatever each half's own noise, so the residual is RMSE(A - B) / 2; a
systematic difference between the halves only raises it (conservative).
reference.json also has every region's mean ratio A / B with its standard
error from the spread of the per-pixel differences.

  PY=${TMPDIR:-/tmp}/cycles-venv/bin/python   # numpy + OpenEXR (../shared/peers/cycles/setup.sh)
  $PY scripts/reference_from_halves.py scenes/cornell-submerged \\
      --a /tmp/cornell-submerged-cycles/run1.exr --a-note "Cycles, 256 spp, seed 1" \\
      --b /tmp/cornell-submerged-mitsuba/half1.exr --b-note "Mitsuba 3, 512 spp, seed 1"
"""
import argparse
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from cycles_reference import read_exr, write_exr, write_png  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("scene_dir", help="writes reference.exr/.png/.json here; regions.json is read from here")
    ap.add_argument("--a", required=True)
    ap.add_argument("--b", required=True)
    ap.add_argument("--a-note", default="")
    ap.add_argument("--b-note", default="")
    a = ap.parse_args()
    out = Path(a.scene_dir)
    ia, ib = read_exr(a.a), read_exr(a.b)
    ref = 0.5 * (ia + ib)
    diff = float(np.sqrt(np.mean((ia - ib) ** 2)))
    regions = {}
    regions_path = out / "regions.json"
    if regions_path.exists():
        for name, (x0, y0, x1, y1) in next(iter(json.loads(regions_path.read_text()).values())).items():
            pa, pb = ia[y0:y1, x0:x1].reshape(-1, 3), ib[y0:y1, x0:x1].reshape(-1, 3)
            mb = np.maximum(pb.mean(0), 1e-12)
            regions[name] = {"mean": [round(float(x), 5) for x in (0.5 * (pa + pb)).mean(0)],
                             "ratio_a_b": [round(float(x), 4) for x in pa.mean(0) / mb],
                             "se": [round(float(x), 4) for x in (pa - pb).std(0, ddof=1) / np.sqrt(len(pa)) / mb]}
    write_exr(out / "reference.exr", ref)
    write_png(out / "reference.png", ref)
    summary = {"half_a": a.a_note or a.a, "half_b": a.b_note or a.b, "width": ref.shape[1],
               "rmse_between_halves": diff, "residual_rmse": diff / 2,
               "mean_rgb": [float(x) for x in ref.mean(axis=(0, 1))], "regions": regions}
    (out / "reference.json").write_text(json.dumps(summary, indent=1) + "\n")
    print(json.dumps(summary, indent=1))


if __name__ == "__main__":
    main()

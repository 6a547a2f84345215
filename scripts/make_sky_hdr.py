#!/usr/bin/env python3
"""Writes a procedural equirectangular sky as a Radiance .hdr (no dependencies):
a blue gradient brighter towards the horizon, a dim brown ground and a sun disc,
in photonmap's orientation (docs/environment.md: row 0 = +Y, the image
centre looks along +X, u = 0.75 along +Z).

  scripts/make_sky_hdr.py OUT.hdr [--width 512] [--sun-elevation 35] [--sun-azimuth 60]
                          [--sun-radiance 150] [--sun-radius 2.5]

Sun azimuth in degrees about +Y, 0 = +X, 90 = +Z (towards a default camera)."""

import argparse
import math


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out")
    ap.add_argument("--width", type=int, default=512)
    ap.add_argument("--sun-elevation", type=float, default=35.0)
    ap.add_argument("--sun-azimuth", type=float, default=60.0)
    ap.add_argument("--sun-radiance", type=float, default=150.0)
    ap.add_argument("--sun-radius", type=float, default=2.5, help="degrees")
    a = ap.parse_args()
    w, h = a.width, a.width // 2
    el, az = math.radians(a.sun_elevation), math.radians(a.sun_azimuth)
    sun = (math.cos(el) * math.cos(az), math.sin(el), math.cos(el) * math.sin(az))
    cos_sun = math.cos(math.radians(a.sun_radius))
    out = bytearray(f"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y {h} +X {w}\n".encode())
    for y in range(h):
        theta = math.pi * (y + 0.5) / h
        for x in range(w):
            phi = 2.0 * math.pi * ((x + 0.5) / w - 0.5)
            d = (math.sin(theta) * math.cos(phi), math.cos(theta), math.sin(theta) * math.sin(phi))
            if d[1] >= 0.0:
                t = 1.0 - d[1]  # 0 at the zenith, 1 at the horizon
                rgb = [0.25 + 0.75 * t ** 3, 0.45 + 0.55 * t ** 3, 1.0]
                rgb = [c * (0.8 + 0.4 * t) for c in rgb]
                # Glow around the sun.
                c = max(0.0, sum(p * q for p, q in zip(d, sun)))
                rgb = [v + 0.6 * c ** 64 for v in rgb]
            else:
                rgb = [0.18, 0.15, 0.12]
            if sum(p * q for p, q in zip(d, sun)) >= cos_sun:
                rgb = [a.sun_radiance, a.sun_radiance * 0.92, a.sun_radiance * 0.8]
            m = max(rgb)
            mant, e = math.frexp(m)
            f = mant * 256.0 / m
            out += bytes([min(255, int(v * f)) for v in rgb] + [e + 128])
    with open(a.out, "wb") as fh:
        fh.write(out)


if __name__ == "__main__":
    main()

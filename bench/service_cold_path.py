#!/usr/bin/env python3
"""The service's cold path against the library's, in one run: POST of
cornell-glass to its first 512^2 default frame through a fresh photonmapd,
and the CLI's scene load + photon maps + first frame of the same scene and
settings, alternately, `--pairs` times. Reports each and their ratio
(median of the pairs).

    service_cold_path.py --photonmapd build/service/photonmapd
                         --cli build/libphotonmap/photonmap [--pairs 3] [--json out.json]
"""
from __future__ import annotations

import argparse
import json
import re
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

import requests

REPO = Path(__file__).resolve().parent.parent
SCENE = REPO / "scenes" / "cornell-glass" / "cornell-glass.gltf"


def load_average():
    return float(Path("/proc/loadavg").read_text().split()[0])


def service_cold(binary: str, tmp: Path, i: int) -> dict:
    data = tmp / f"data{i}"
    proc = subprocess.Popen([binary, "--host", "127.0.0.1", "--port", "0", "--data-dir", str(data), "--no-web",
                             "--quiet"], stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, stdin=subprocess.DEVNULL)
    try:
        url = None
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline and url is None:
            m = re.match(r"listening on (http://\S+)", proc.stdout.readline().decode())
            url = m.group(1) if m else None
        body = SCENE.read_bytes()
        t0 = time.monotonic()
        r = requests.post(f"{url}/v1/scenes", data=body, headers={"Content-Type": "model/gltf+json"}, timeout=120)
        r.raise_for_status()
        sid = r.json()["id"]
        t_post = time.monotonic() - t0
        f = requests.get(f"{url}/v1/scenes/{sid}/frame", params={"width": 512, "height": 512, "wait": 120},
                         timeout=240)
        f.raise_for_status()
        total = time.monotonic() - t0
        return {"seconds": total, "post_seconds": t_post, "server_timing": f.headers.get("Server-Timing"),
                "predicted_frame_seconds": float(f.headers.get("X-Photonmap-Predicted-Seconds", "nan"))}
    finally:
        proc.terminate()
        proc.wait(timeout=60)


def library_cold(cli: str, tmp: Path) -> dict:
    out = tmp / "cli.exr"
    t0 = time.monotonic()
    p = subprocess.run([cli, "render", str(SCENE), "--out", str(out), "--png", str(tmp / "cli.png")],
                       capture_output=True, text=True, timeout=300)
    wall = time.monotonic() - t0
    phases = {}
    for line in p.stderr.splitlines():
        m = re.match(r"\s+(.+?)\s+([0-9.]+)$", line)
        if m:
            phases[m.group(1)] = float(m.group(2))
    # Scene load + photon maps + first frame: the CLI's total without writing its files.
    seconds = phases.get("total", wall) - phases.get("write images", 0.0)
    return {"seconds": seconds, "process_wall_seconds": wall, "phases": phases}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--photonmapd", required=True)
    ap.add_argument("--cli", required=True)
    ap.add_argument("--pairs", type=int, default=3)
    ap.add_argument("--json")
    args = ap.parse_args()
    out = {"bench": "service_cold_path", "load_start": load_average(), "pairs": []}
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        for i in range(args.pairs):
            lib = library_cold(args.cli, tmp)
            svc = service_cold(args.photonmapd, tmp, i)
            out["pairs"].append({"library": lib, "service": svc, "ratio": svc["seconds"] / lib["seconds"]})
    out["median_library_seconds"] = statistics.median(p["library"]["seconds"] for p in out["pairs"])
    out["median_service_seconds"] = statistics.median(p["service"]["seconds"] for p in out["pairs"])
    out["median_ratio"] = statistics.median(p["ratio"] for p in out["pairs"])
    out["load_end"] = load_average()
    text = json.dumps(out, indent=1)
    print(text)
    if args.json:
        Path(args.json).write_text(text + "\n")


if __name__ == "__main__":
    main()

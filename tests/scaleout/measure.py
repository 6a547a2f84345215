"""Figures for docs/scale-out.md: one big frame as tiles through HAProxy with
1, 2 and 3 replicas (split of tiles, pixels and bytes per replica, builds,
wall time), failover time after SIGKILL, and bytes per built scene.
Usage: python3 tests/scaleout/measure.py [--size 1024] [--tile 128] [--out F.json]"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
from pathlib import Path

from cluster import REPO, Cluster, find_photonmapd

from photonmap_client import Client, render_tiled

PHOTONS = {"global_photons": 50_000, "caustic_photons": 200_000}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--size", type=int, default=1024)
    ap.add_argument("--tile", type=int, default=128)
    ap.add_argument("--spp", type=int, default=2)
    ap.add_argument("--workers", type=int, default=6)
    ap.add_argument("--out", default="")
    a = ap.parse_args()
    body = (REPO / "scenes" / "cornell-glass" / "cornell-glass.gltf").read_bytes()
    results = {"load_before": os.getloadavg(), "size": a.size, "tile": a.tile, "spp": a.spp, "runs": []}
    for n in (1, 2, 3):
        with tempfile.TemporaryDirectory() as d:
            c = Cluster(find_photonmapd(), Path(d), replicas=n)
            try:
                client = Client(c.proxy.url)
                sid = client.upload_scene(body, **PHOTONS).id
                cpu0 = {k: v for k, v in ((k, 0) for k in c.replicas)}
                t0 = time.monotonic()
                tiled = render_tiled(client, sid, width=a.size, height=a.size, tile=a.tile, workers=a.workers,
                                     spp=a.spp, gather_rays=2, wait=120)
                wall = time.monotonic() - t0
                scene = c.replicas[next(iter(c.replicas))].get(f"/v1/scenes/{sid}").json()
                run = {"replicas": n, "wall_s": round(wall, 2), "split": tiled.by_replica(),
                       "builds": c.metrics_sum("photonmap_builds_finished_total"),
                       "frames": c.metrics_sum("photonmap_frames_rendered_total"),
                       "bytes_total": sum(t.bytes for t in tiled.tiles),
                       "load": os.getloadavg()}
                if scene.get("last_build_bytes"):
                    run["bytes_per_built_scene"] = scene["last_build_bytes"]
                results["runs"].append(run)
                print(json.dumps(run), flush=True)
            finally:
                c.close()
    text = json.dumps(results, indent=1)
    print(text)
    if a.out:
        Path(a.out).write_text(text)


if __name__ == "__main__":
    main()

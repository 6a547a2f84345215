"""Figures for docs/scale-out.md, CPU seconds where the machine is shared:
one big frame as tiles through HAProxy with 1, 2 and 3 replicas (split of
tiles, pixels, bytes and CPU seconds per replica, builds), a hot scene under
hash-balance-factor, failover time after SIGKILL, bytes per built scene and
CPU seconds per frame by resolution and quality.
Usage: python3 tests/scaleout/measure.py [--size 512] [--tile 128] [--out F.json]"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
from pathlib import Path

import signal
import threading
from concurrent.futures import ThreadPoolExecutor

from cluster import REPO, Cluster, find_photonmapd

from photonmap_client import Client, render_tiled

PHOTONS = {"global_photons": 50_000, "caustic_photons": 200_000}


def cpu_seconds(pid: int) -> float:
    f = open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()
    return (int(f[11]) + int(f[12])) / os.sysconf("SC_CLK_TCK")


def cpu_by_replica(c: Cluster) -> dict[str, float]:
    return {n: cpu_seconds(r.proc.pid) for n, r in c.replicas.items() if r.proc.poll() is None}


def hot_scene(body: bytes, clients: int = 12, requests: int = 48) -> dict:
    """One scene, many parallel clients: how hash-balance-factor spreads it."""
    with tempfile.TemporaryDirectory() as d:
        c = Cluster(find_photonmapd(), Path(d), replicas=3)
        try:
            client = Client(c.proxy.url)
            sid = client.upload_scene(body, **PHOTONS).id
            client.frame(sid, width=32, height=32, spp=1, wait=120)
            served: dict[str, int] = {}
            lock = threading.Lock()

            def one(_):
                f = client.frame(sid, width=64, height=64, spp=2, gather_rays=2, wait=120)
                with lock:
                    r = f.headers.get("x-photonmap-replica", "?")
                    served[r] = served.get(r, 0) + 1

            with ThreadPoolExecutor(clients) as pool:
                list(pool.map(one, range(requests)))
            return {"clients": clients, "requests": requests, "served": served,
                    "builds": c.metrics_sum("photonmap_builds_finished_total"), "load": os.getloadavg()}
        finally:
            c.close()


def failover(body: bytes, trials: int = 3) -> list[float]:
    """Seconds from SIGKILL of a scene's owner to its next frame (another replica)."""
    out = []
    for t in range(trials):
        with tempfile.TemporaryDirectory() as d:
            c = Cluster(find_photonmapd(), Path(d), replicas=3)
            try:
                client = Client(c.proxy.url)
                sid = client.upload_scene(body, seed=100 + t, **PHOTONS).id
                owner = client.frame(sid, width=32, height=32, spp=1, wait=120).headers["x-photonmap-replica"]
                t0 = time.monotonic()
                c.replicas[owner].proc.send_signal(signal.SIGKILL)
                f = client.frame(sid, width=32, height=32, spp=1, wait=120)
                out.append(round(time.monotonic() - t0, 3))
                assert f.headers["x-photonmap-replica"] != owner
            finally:
                c.close()
    return out


def frame_costs(body: bytes) -> list[dict]:
    """CPU seconds per frame on one replica, by resolution and quality preset."""
    rows = []
    with tempfile.TemporaryDirectory() as d:
        c = Cluster(find_photonmapd(), Path(d), replicas=1)
        try:
            client = Client(c.proxy.url)
            srv = next(iter(c.replicas.values()))
            for quality in ("preview", "default"):
                sid = client.upload_scene(body, quality=quality).id
                client.frame(sid, width=16, height=16, spp=1, wait=600)
                scene = srv.get(f"/v1/scenes/{sid}").json()
                for size in (128, 256, 512):
                    n = 3 if size < 512 else 1
                    c0 = cpu_seconds(srv.proc.pid)
                    for _ in range(n):
                        client._frame(f"/v1/scenes/{sid}/frame",
                                      {"width": size, "height": size, "quality": quality, "wait": 600})
                    cpu = (cpu_seconds(srv.proc.pid) - c0) / n
                    rows.append({"quality": quality, "size": size, "cpu_s_per_frame": round(cpu, 3),
                                 "frames_per_cpu_second": round(1 / cpu, 3) if cpu else None,
                                 "scene_bytes": scene["bytes"]["scene"], "map_bytes": scene["bytes"]["maps"],
                                 "build_s": scene.get("timings", {}).get("build total")})
                    print(json.dumps(rows[-1]), flush=True)
        finally:
            c.close()
    return rows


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
                cpu0 = cpu_by_replica(c)
                t0 = time.monotonic()
                tiled = render_tiled(client, sid, width=a.size, height=a.size, tile=a.tile, workers=a.workers,
                                     spp=a.spp, gather_rays=2, wait=120)
                wall = time.monotonic() - t0
                cpu1 = cpu_by_replica(c)
                scene = c.replicas[next(iter(c.replicas))].get(f"/v1/scenes/{sid}").json()
                run = {"replicas": n, "wall_s": round(wall, 2), "split": tiled.by_replica(),
                       "builds": c.metrics_sum("photonmap_builds_finished_total"),
                       "frames": c.metrics_sum("photonmap_frames_rendered_total"),
                       "bytes_total": sum(t.bytes for t in tiled.tiles),
                       "cpu_s": {n: round(cpu1[n] - cpu0[n], 2) for n in cpu1},
                       "load": os.getloadavg()}
                if scene.get("last_build_bytes"):
                    run["bytes_per_built_scene"] = scene["last_build_bytes"]
                results["runs"].append(run)
                print(json.dumps(run), flush=True)
            finally:
                c.close()
    results["hot_scene"] = hot_scene(body)
    print(json.dumps(results["hot_scene"]), flush=True)
    results["failover_s"] = failover(body)
    print("failover", results["failover_s"], flush=True)
    results["frame_costs"] = frame_costs(body)
    results["load_after"] = os.getloadavg()
    text = json.dumps(results, indent=1)
    print(text)
    if a.out:
        Path(a.out).write_text(text)


if __name__ == "__main__":
    main()

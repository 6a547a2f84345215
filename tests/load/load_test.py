#!/usr/bin/env python3
"""Load test of photonmapd: N concurrent clients fetch the frames of a camera
path on a cached scene, over loopback only, bounded in request count and
duration. Reports throughput, latency percentiles, errors, and what the server
did meanwhile (from /metrics: builds, photons traced, kd-trees built), and
writes the figures as JSON.

  python3 tests/load/load_test.py --clients 8 --requests 400 --duration 120 --out load.json

Starts its own photonmapd (--photonmapd, default: the newest build*/service/
photonmapd) on a free 127.0.0.1 port with a temporary data directory, or uses
a running one (--url, which must be a loopback address). With --check it exits
1 unless there were zero errors and zero rebuilds (CI; no timing assertions).
"""

from __future__ import annotations

import argparse
import ipaddress
import json
import math
import os
import platform
import socket
import sys
import tempfile
import threading
import time
from pathlib import Path
from urllib.parse import urlparse

import requests

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "service"))
from photonmapd_process import Photonmapd, find_photonmapd, find_scene, parse_metrics  # noqa: E402


def percentile(sorted_values: list[float], p: float) -> float:
    """Nearest-rank percentile of an ascending list."""
    if not sorted_values:
        return float("nan")
    k = max(0, min(len(sorted_values) - 1, math.ceil(p / 100.0 * len(sorted_values)) - 1))
    return sorted_values[k]


def parse_server_timing(header: str) -> dict[str, float]:
    out = {}
    for part in header.split(","):
        name, _, rest = part.strip().partition(";")
        if rest.startswith("dur="):
            out[name] = float(rest[4:])
    return out


def is_loopback(url: str) -> bool:
    host = urlparse(url).hostname or ""
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        try:
            return all(ipaddress.ip_address(a[4][0]).is_loopback for a in socket.getaddrinfo(host, None))
        except OSError:
            return False


def orbit_keyframes(eye=(0.0, 0.0, 3.9), target=(0.0, 0.0, 0.0), yfov=0.686, radius=0.9, keys=5):
    """Keyframes on a small arc in front of the scene's camera."""
    frames = []
    for k in range(keys):
        a = -0.5 + k / (keys - 1)
        frames.append({"eye": [eye[0] + radius * math.sin(a), eye[1] + 0.15 * math.cos(2 * a), eye[2]],
                       "target": list(target), "yfov": yfov})
    return frames


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--url", help="a running photonmapd (loopback only)")
    ap.add_argument("--photonmapd", help="binary to start (default: newest build*/service/photonmapd)")
    ap.add_argument("--server-arg", action="append", default=[], help="extra flag for the started server")
    ap.add_argument("--scene", help="glTF/GLB to upload (default: the Cornell box)")
    ap.add_argument("--clients", type=int, default=4)
    ap.add_argument("--requests", type=int, default=200, help="total frame requests (upper bound)")
    ap.add_argument("--duration", type=float, default=60.0, help="seconds (upper bound)")
    ap.add_argument("--frames", type=int, default=24, help="poses in the camera path")
    ap.add_argument("--width", type=int, default=128)
    ap.add_argument("--height", type=int, default=128)
    ap.add_argument("--spp", type=int, help="samples per pixel (default: the library's)")
    ap.add_argument("--gather-rays", type=int)
    ap.add_argument("--global-photons", type=int, default=20_000)
    ap.add_argument("--caustic-photons", type=int, default=50_000)
    ap.add_argument("--single", type=int, default=3,
                    help="sequential frames at the scene's camera first (cached re-render latency, one client)")
    ap.add_argument("--out", default="load_test.json")
    ap.add_argument("--check", action="store_true", help="exit 1 unless zero errors and zero rebuilds")
    args = ap.parse_args(argv)
    if args.clients < 1 or args.clients > 256 or args.requests < 1 or args.duration <= 0:
        ap.error("--clients must be in [1, 256], --requests >= 1, --duration > 0")

    scene = Path(args.scene) if args.scene else find_scene("cornell-glass")
    if scene is None or not scene.is_file():
        ap.error("no scene: pass --scene")

    server = None
    tmp = None
    if args.url:
        if not is_loopback(args.url):
            ap.error(f"--url {args.url}: only loopback addresses are load-tested")
        base = args.url.rstrip("/")
    else:
        binary = Path(args.photonmapd) if args.photonmapd else find_photonmapd()
        if binary is None or not binary.is_file():
            ap.error("photonmapd not found: pass --photonmapd or --url")
        tmp = tempfile.TemporaryDirectory(prefix="photonmap-load-")
        server = Photonmapd(binary, Path(tmp.name) / "data", "--quiet",
                            "--http-threads", str(max(32, 2 * args.clients + 8)), *args.server_arg,
                            log_dir=Path(tmp.name)).start()
        base = server.url

    try:
        return run(args, base, scene)
    finally:
        if server:
            rc = server.stop()
            if rc != 0:
                print(f"photonmapd exited with {rc}", file=sys.stderr)
        if tmp:
            tmp.cleanup()


def run(args, base: str, scene: Path) -> int:
    http = requests.Session()
    frame_params = {"width": args.width, "height": args.height}
    if args.spp:
        frame_params["spp"] = args.spp
    if args.gather_rays:
        frame_params["gather_rays"] = args.gather_rays

    # Upload and build: the cold part, timed.
    body = scene.read_bytes()
    ctype = "model/gltf-binary" if body[:4] == b"glTF" else "model/gltf+json"
    t0 = time.monotonic()
    r = http.post(f"{base}/v1/scenes", data=body, headers={"Content-Type": ctype}, timeout=120,
                  params={"global_photons": args.global_photons, "caustic_photons": args.caustic_photons})
    r.raise_for_status()
    sid = r.json()["id"]
    while True:
        s = http.get(f"{base}/v1/scenes/{sid}", timeout=60).json()
        if s["status"] == "ready":
            break
        if s["status"] == "failed":
            raise SystemExit(f"build failed: {s.get('error')}")
        if time.monotonic() - t0 > 3600:
            raise SystemExit("build did not finish within an hour")
        time.sleep(0.05)
    cold_s = time.monotonic() - t0
    print(f"scene {sid}: ready after {cold_s:.2f} s (build total {s['timings'].get('build total', 0):.2f} s)")

    # Cached re-renders at the scene's own camera, one client.
    single = []
    for _ in range(args.single):
        t = time.monotonic()
        fr = http.get(f"{base}/v1/scenes/{sid}/frame", params=frame_params, timeout=600)
        fr.raise_for_status()
        single.append(time.monotonic() - t)
    if single:
        print(f"cached re-render at {args.width}x{args.height}: median {sorted(single)[len(single) // 2]:.3f} s")

    path = http.post(f"{base}/v1/scenes/{sid}/paths",
                     json={"keyframes": orbit_keyframes(), "frames": args.frames}, timeout=60)
    path.raise_for_status()
    pid = path.json()["id"]

    before = parse_metrics(http.get(f"{base}/metrics", timeout=60).text)

    # The concurrent phase.
    lock = threading.Lock()
    issued = 0
    latencies: list[float] = []
    timings: dict[str, list[float]] = {}
    errors: dict[str, int] = {}
    cache_hits = 0
    deadline = time.monotonic() + args.duration

    def client():
        nonlocal issued, cache_hits
        session = requests.Session()
        while True:
            with lock:
                if issued >= args.requests or time.monotonic() >= deadline:
                    break
                index = issued % args.frames
                issued += 1
            t = time.monotonic()
            try:
                resp = session.get(f"{base}/v1/scenes/{sid}/paths/{pid}/frames/{index}", params=frame_params,
                                   timeout=max(10.0, deadline - t + 60))
                elapsed = time.monotonic() - t
                ok = resp.status_code == 200 and resp.content[:4] == b"\x89PNG"
                key = None if ok else f"HTTP {resp.status_code}"
            except requests.RequestException as e:
                elapsed, ok, key, resp = time.monotonic() - t, False, type(e).__name__, None
            with lock:
                if ok:
                    latencies.append(elapsed)
                    cache_hits += resp.headers.get("X-Photonmap-Cache") == "hit"
                    for name, ms in parse_server_timing(resp.headers.get("Server-Timing", "")).items():
                        timings.setdefault(name, []).append(ms)
                else:
                    errors[key] = errors.get(key, 0) + 1
        session.close()

    t_start = time.monotonic()
    threads = [threading.Thread(target=client) for _ in range(args.clients)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    wall = time.monotonic() - t_start
    after = parse_metrics(http.get(f"{base}/metrics", timeout=60).text)

    def delta(name):
        return after.get(name, 0.0) - before.get(name, 0.0)

    lat = sorted(latencies)
    n_err = sum(errors.values())
    result = {
        "scene": str(scene.name), "scene_id": sid, "path_frames": args.frames,
        "clients": args.clients, "requests": len(lat) + n_err, "ok": len(lat), "errors": n_err,
        "errors_by_kind": errors,
        "duration_s": round(wall, 3),
        "throughput_fps": round(len(lat) / wall, 3) if wall > 0 else 0.0,
        "latency_ms": {k: round(v * 1000, 1) for k, v in (
            ("p50", percentile(lat, 50)), ("p95", percentile(lat, 95)), ("p99", percentile(lat, 99)),
            ("mean", sum(lat) / len(lat) if lat else float("nan")), ("max", lat[-1] if lat else float("nan")))},
        "server_timing_mean_ms": {k: round(sum(v) / len(v), 1) for k, v in timings.items()},
        "cache_hit_fraction": round(cache_hits / len(lat), 4) if lat else 0.0,
        "rebuilds": delta("photonmap_builds_started_total"),
        "photons_traced_during_run": delta("photonmap_photons_traced_total"),
        "kdtrees_built_during_run": delta("photonmap_kdtrees_built_total"),
        "frame": frame_params,
        "photons": {"global": args.global_photons, "caustic": args.caustic_photons},
        "cold_build_s": round(cold_s, 3),
        "build_timings_s": s.get("timings", {}),
        "cached_rerender_single_client_s": [round(x, 3) for x in single],
        "machine": {"cpus": os.cpu_count(), "platform": platform.platform()},
    }
    Path(args.out).write_text(json.dumps(result, indent=2) + "\n")
    L = result["latency_ms"]
    print(f"{result['ok']} frames by {args.clients} clients in {wall:.1f} s: {result['throughput_fps']} frames/s, "
          f"latency p50 {L['p50']} ms, p95 {L['p95']} ms, p99 {L['p99']} ms; errors {n_err} {errors or ''}; "
          f"rebuilds {result['rebuilds']:.0f}, photons traced {result['photons_traced_during_run']:.0f}, "
          f"kd-trees {result['kdtrees_built_during_run']:.0f}  -> {args.out}")
    if args.check:
        failed = n_err > 0 or result["rebuilds"] != 0 or result["photons_traced_during_run"] != 0 \
            or result["kdtrees_built_during_run"] != 0 or result["ok"] == 0
        if failed:
            print("load test check FAILED: expected zero errors and zero rebuilds", file=sys.stderr)
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())

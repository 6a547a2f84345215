#!/usr/bin/env python3
"""Two tenants on one photonmapd, the costly one first (the cost model's
fair queuing, docs/cost-model.md):

  tenant A keeps 8 builds of 10M + 10M photons and 16 frames of 2048^2
  queued; meanwhile tenant B uploads a new small scene and asks for 128^2
  frames. Measured: B's first frame (upload to image) against A's build
  time, and B's cached frames (p50, p99).

    fairness_bench.py --photonmapd build/service/photonmapd --json out.json
                      [--builds 8] [--frames 16] [--b-frames 40] [--smoke]

Bounded: every request has a timeout, and the run stops the server (and
with it A's backlog) once B's frames are measured. --smoke shrinks A's
work (CI).
"""
from __future__ import annotations

import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import requests

REPO = Path(__file__).resolve().parent.parent
SCENE = REPO / "scenes" / "cornell-glass" / "cornell-glass.gltf"
TOKEN_A, TOKEN_B = "bench-token-tenant-a-000001", "bench-token-tenant-b-000002"
OPERATOR = "bench-token-operator-0000003"


def auth(token):
    return {"Authorization": f"Bearer {token}"}


def start(binary, data, tokens, log):
    proc = subprocess.Popen([binary, "--host", "127.0.0.1", "--port", "0", "--data-dir", str(data), "--no-web",
                             "--quiet", "--auth-tokens", str(tokens), "--metrics-token", OPERATOR],
                            stdout=subprocess.PIPE, stderr=log, stdin=subprocess.DEVNULL)
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline:
        line = proc.stdout.readline().decode()
        m = re.match(r"listening on (http://\S+)", line)
        if m:
            return proc, m.group(1)
    proc.kill()
    raise RuntimeError("photonmapd did not start")


def upload(url, body, params, token):
    r = requests.post(f"{url}/v1/scenes", data=body, params=params, timeout=120,
                      headers={"Content-Type": "model/gltf+json", **auth(token)})
    r.raise_for_status()
    return r.json()


def load_average():
    return float(Path("/proc/loadavg").read_text().split()[0])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--photonmapd", required=True)
    ap.add_argument("--json")
    ap.add_argument("--builds", type=int, default=8)
    ap.add_argument("--photons", type=int, default=10_000_000)
    ap.add_argument("--frames", type=int, default=16)
    ap.add_argument("--frame-size", type=int, default=2048)
    ap.add_argument("--b-frames", type=int, default=40)
    ap.add_argument("--smoke", action="store_true")
    args = ap.parse_args()
    if args.smoke:
        args.builds, args.photons, args.frames, args.frame_size, args.b_frames = 2, 300_000, 4, 512, 8
    body = SCENE.read_bytes()
    out = {"bench": "fairness", "args": vars(args), "load_start": load_average()}
    with tempfile.TemporaryDirectory() as tmp:
        tokens = Path(tmp) / "tokens"
        tokens.write_text(f"{TOKEN_A} alpha\n{TOKEN_B} beta\n")
        log = open(Path(tmp) / "photonmapd.log", "wb")
        proc, url = start(args.photonmapd, Path(tmp) / "data", tokens, log)
        stop = threading.Event()
        try:
            # A's small scene for its frames, built first.
            sa = upload(url, body, {"quality": "preview"}, TOKEN_A)["id"]
            requests.get(f"{url}/v1/scenes/{sa}/frame", params={"width": 16, "height": 16, "wait": 120},
                         headers=auth(TOKEN_A), timeout=180).raise_for_status()
            a_builds = []
            for i in range(args.builds):
                s = upload(url, body, {"global_photons": args.photons, "caustic_photons": args.photons,
                                       "seed": 100 + i}, TOKEN_A)
                a_builds.append(s["id"])
            out["a_build_predicted_seconds"] = s["cost"]["predicted"]["build_seconds"]
            a_frames_done = []

            def a_frame(i):
                try:
                    r = requests.get(f"{url}/v1/scenes/{sa}/frame", headers=auth(TOKEN_A), timeout=900,
                                     params={"width": args.frame_size, "height": args.frame_size, "seed": i})
                    a_frames_done.append(r.status_code)
                except requests.RequestException:
                    pass

            threads = [threading.Thread(target=a_frame, args=(i,), daemon=True) for i in range(args.frames)]
            for t in threads:
                t.start()
            time.sleep(1.0)  # A's frames reach the queue
            # B: a new small scene, its first 128^2 frame from upload to image.
            t0 = time.monotonic()
            sb = upload(url, body, {"quality": "preview", "seed": 9}, TOKEN_B)["id"]
            r = requests.get(f"{url}/v1/scenes/{sb}/frame", params={"width": 128, "height": 128, "wait": 600},
                             headers=auth(TOKEN_B), timeout=900)
            if not r.ok:
                raise RuntimeError(f"B's first frame: {r.status_code} {r.text}")
            out["b_first_frame_seconds"] = time.monotonic() - t0
            lat = []
            for i in range(args.b_frames):
                t1 = time.monotonic()
                r = requests.get(f"{url}/v1/scenes/{sb}/frame", params={"width": 128, "height": 128},
                                 headers=auth(TOKEN_B), timeout=300)
                r.raise_for_status()
                lat.append(time.monotonic() - t1)
            lat.sort()
            out["b_cached_frames"] = len(lat)
            out["b_cached_p50_seconds"] = statistics.median(lat)
            out["b_cached_p99_seconds"] = lat[min(len(lat) - 1, int(round(0.99 * (len(lat) - 1))))]
            out["b_cached_max_seconds"] = lat[-1]
            # A's build time: the first of A's builds to finish (waited for, bounded).
            deadline = time.monotonic() + (900 if not args.smoke else 120)
            a_build = None
            while time.monotonic() < deadline and a_build is None:
                for sid in a_builds:
                    s = requests.get(f"{url}/v1/scenes/{sid}", headers=auth(TOKEN_A), timeout=30).json()
                    if s.get("cost", {}).get("actual"):
                        a_build = s["cost"]["actual"]["build_seconds"]
                        break
                time.sleep(1.0)
            out["a_build_seconds"] = a_build
            out["a_frames_done_while_measured"] = len(a_frames_done)
            m = requests.get(f"{url}/metrics", headers=auth(OPERATOR), timeout=30).text
            for line in m.splitlines():
                if line.startswith("photonmap_queued_work_seconds"):
                    out["queued_work_seconds_at_end"] = float(line.split()[-1])
            if a_build is not None:
                out["b_first_frame_within_a_build_plus_5s"] = out["b_first_frame_seconds"] <= a_build + 5.0
            out["b_cached_p99_within_2s"] = out["b_cached_p99_seconds"] <= 2.0
        finally:
            stop.set()
            proc.terminate()
            try:
                proc.wait(timeout=60)
            except subprocess.TimeoutExpired:
                proc.kill()
            log.close()
    out["load_end"] = load_average()
    text = json.dumps(out, indent=1)
    print(text)
    if args.json:
        Path(args.json).write_text(text + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())

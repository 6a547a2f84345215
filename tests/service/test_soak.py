"""A bounded soak of one photonmapd at its default limits (loopback):
uploads, frames, camera paths, deletes, bad inputs and slow clients mixed for
PHOTONMAP_SOAK_SECONDS (CTest service.soak sets 120; skipped otherwise, so the
plain pytest run does not pay for it). Asserts: zero 5xx on valid requests,
every bad input answered 4xx, /healthz always answered, peak RSS within the
stated budget, no temporary file left in the data directory.

`PHOTONMAP_SOAK_SECONDS=600 python3 -m pytest -s tests/service/test_soak.py`
runs a longer one and prints the figures."""

from __future__ import annotations

import gzip
import json
import os
import random
import sys
import threading
import time
from collections import Counter
from pathlib import Path

import pytest
import requests

sys.path.insert(0, str(Path(__file__).resolve().parent))
from hostile import MiB, connect, peak_rss, raw_request  # noqa: E402

# The cache holds built scenes up to its budget (default 2 GiB, which would be
# the process's size under enough distinct scenes): the soak runs with a 64 MiB
# budget so that evictions happen, and the RSS budget is that plus 320 MiB for
# requests in flight, frames, allocator slack and the process itself.
CACHE = "64M"
RSS_BUDGET = (64 + 320) * MiB
PHOTONS = {"global_photons": 20_000, "caustic_photons": 50_000}
FRAME = {"width": 24, "height": 24, "spp": 1, "wait": 30}


class Soak:
    def __init__(self, srv, scene: bytes, seconds: float):
        self.srv, self.scene, self.seconds = srv, scene, seconds
        self.deadline = time.monotonic() + seconds
        self.lock = threading.Lock()
        self.valid = Counter()      # status of valid requests
        self.bad = Counter()        # status of bad inputs
        self.failures: list[str] = []
        self.ids: list[str] = []
        self.healthz_max = 0.0
        self.slow_connections = 0

    def running(self) -> bool:
        return time.monotonic() < self.deadline

    def record_valid(self, what: str, r: requests.Response, ok=(200, 201, 202, 204, 404, 429)) -> None:
        with self.lock:
            self.valid[r.status_code] += 1
            if r.status_code >= 500 or r.status_code not in ok:
                self.failures.append(f"{what}: {r.status_code} {r.text[:200]}")

    def record_bad(self, what: str, status: int) -> None:
        with self.lock:
            self.bad[status] += 1
            if not 400 <= status < 500:
                self.failures.append(f"bad input {what}: {status}")

    def uploader(self, seeds: range) -> None:
        s = requests.Session()
        while self.running():
            seed = random.choice(seeds)
            r = s.post(self.srv.url + "/v1/scenes", data=self.scene, params={**PHOTONS, "seed": seed},
                       headers={"Content-Type": "model/gltf+json"}, timeout=60)
            self.record_valid("upload", r)
            if r.status_code in (200, 202):
                with self.lock:
                    if r.json()["id"] not in self.ids:
                        self.ids.append(r.json()["id"])
            time.sleep(0.2)

    def pick(self) -> str | None:
        with self.lock:
            return random.choice(self.ids) if self.ids else None

    def framer(self) -> None:
        s = requests.Session()
        while self.running():
            sid = self.pick()
            if not sid:
                time.sleep(0.1)
                continue
            r = s.get(f"{self.srv.url}/v1/scenes/{sid}/frame", params={**FRAME, "seed": random.randint(1, 9)},
                      timeout=90)
            self.record_valid("frame", r)

    def pather(self) -> None:
        s = requests.Session()
        while self.running():
            sid = self.pick()
            if not sid:
                time.sleep(0.1)
                continue
            path = {"poses": [{"eye": [0.0, 1.0, 3.0 + 0.1 * i], "target": [0.0, 1.0, 0.0]} for i in range(2)]}
            r = s.post(f"{self.srv.url}/v1/scenes/{sid}/paths", json=path, timeout=60)
            self.record_valid("path", r)
            if r.status_code == 201:
                r = s.get(f"{self.srv.url}{r.headers['Location']}/frames/1",
                          params={"width": 16, "height": 16, "spp": 1, "wait": 30}, timeout=90)
                self.record_valid("path frame", r)
            time.sleep(0.3)

    def deleter(self) -> None:
        """Uploads scenes of its own seeds and deletes them again."""
        s = requests.Session()
        while self.running():
            r = s.post(self.srv.url + "/v1/scenes", data=self.scene,
                       params={**PHOTONS, "seed": random.randint(1000, 1005)},
                       headers={"Content-Type": "model/gltf+json"}, timeout=60)
            self.record_valid("upload to delete", r)
            if r.status_code in (200, 202):
                time.sleep(random.uniform(0.0, 1.0))
                self.record_valid("delete", s.delete(f"{self.srv.url}/v1/scenes/{r.json()['id']}", timeout=60))
            time.sleep(0.5)

    def bad_inputs(self) -> None:
        s = requests.Session()
        url = self.srv.url
        cases = [
            ("garbage", lambda: s.post(url + "/v1/scenes", data=os.urandom(4096),
                                       headers={"Content-Type": "model/gltf-binary"}, timeout=30)),
            ("deep json", lambda: s.post(url + "/v1/scenes", data=b"[" * 300_000,
                                         headers={"Content-Type": "model/gltf+json"}, timeout=30)),
            ("gzip bomb", lambda: s.post(url + "/v1/scenes", data=gzip.compress(bytes(100 * MiB), 1),
                                         headers={"Content-Type": "model/gltf+json", "Content-Encoding": "gzip"},
                                         timeout=60)),
            ("bad param", lambda: s.get(url + "/v1/scenes/0123456789abcdef/frame?width=-3", timeout=30)),
            ("dup param", lambda: s.post(url + "/v1/scenes?seed=1&seed=1", data=self.scene, timeout=30)),
            ("form", lambda: s.post(url + "/v1/scenes", data={"a": "b"}, timeout=30)),
            ("external uri", lambda: s.post(url + "/v1/scenes", data=json.dumps(
                {"asset": {"version": "2.0"}, "buffers": [{"uri": "/etc/passwd", "byteLength": 4}]}),
                headers={"Content-Type": "model/gltf+json"}, timeout=30)),
            ("many ranges", lambda: s.get(url + "/v1/scenes", headers={"Range": "bytes=" + ",".join(["0-"] * 500)},
                                          timeout=30)),
        ]
        raw = [
            ("absurd length", b"POST /v1/scenes HTTP/1.1\r\nHost: x\r\nContent-Length: 99999999999999999999\r\n\r\n"),
            ("negative length", b"POST /v1/scenes HTTP/1.1\r\nHost: x\r\nContent-Length: -5\r\n\r\n"),
            ("long line", b"GET /" + b"x" * 9000 + b" HTTP/1.1\r\nHost: x\r\n\r\n"),
        ]
        while self.running():
            name, call = random.choice(cases)
            r = call()
            if name == "many ranges":  # a valid request whose Range is ignored
                self.record_valid(name, r, ok=(200,))
            else:
                self.record_bad(name, r.status_code)
            name, head = random.choice(raw)
            try:
                status, _, _ = raw_request(self.srv, head, timeout=30)
                self.record_bad(name, status)
            except OSError as e:
                with self.lock:
                    self.failures.append(f"bad input {name}: no answer ({e})")
            time.sleep(0.2)

    def slow_client(self) -> None:
        """Trickles header lines until the server cuts it (head timeout), then again."""
        while self.running():
            sock = None
            try:
                sock = connect(self.srv)
                with self.lock:
                    self.slow_connections += 1
                sock.sendall(b"GET /healthz HTTP/1.1\r\nHost: x\r\n")
                k = 0
                while self.running():
                    sock.sendall(f"X-{k}: y\r\n".encode())
                    k += 1
                    time.sleep(1.0)
            except OSError:
                pass
            finally:
                if sock:
                    sock.close()

    def watcher(self) -> None:
        while self.running():
            t0 = time.monotonic()
            try:
                r = requests.get(self.srv.url + "/healthz", timeout=10)
                self.record_valid("healthz", r, ok=(200,))
            except requests.RequestException as e:
                with self.lock:
                    self.failures.append(f"healthz: {e}")
            with self.lock:
                self.healthz_max = max(self.healthz_max, time.monotonic() - t0)
            time.sleep(0.5)

    def run(self) -> dict:
        workers = [(self.uploader, (range(0, 6),)), (self.framer, ()), (self.framer, ()), (self.pather, ()),
                   (self.deleter, ()), (self.bad_inputs, ()), (self.watcher, ())]
        workers += [(self.slow_client, ())] * 10
        threads = [threading.Thread(target=self._guard, args=(f, a), daemon=True) for f, a in workers]
        for t in threads:
            t.start()
        for t in threads:
            t.join(self.seconds + 120)
        return {"seconds": self.seconds, "valid": dict(self.valid), "bad": dict(self.bad),
                "healthz_max_s": round(self.healthz_max, 3), "slow_connections": self.slow_connections,
                "scenes_seen": len(self.ids), "peak_rss_mib": round(peak_rss(self.srv) / MiB, 1),
                "failures": self.failures[:20]}

    def _guard(self, f, args) -> None:
        try:
            f(*args)
        except Exception as e:  # a worker's crash is a failure of the soak, not a silent stop
            with self.lock:
                self.failures.append(f"{f.__name__} raised {type(e).__name__}: {e}")


def temporaries(data_dir: Path) -> list[str]:
    return [str(p) for p in data_dir.rglob("*") if ".tmp" in p.name or p.name.startswith("tmp")]


def soak(start_server, cornell_bytes, seconds: float) -> dict:
    srv = start_server("--cache-bytes", CACHE)
    result = Soak(srv, cornell_bytes, seconds).run()
    metrics = srv.metrics()
    result["frames_rendered"] = metrics.get("photonmap_frames_rendered_total", 0)
    result["head_timeouts"] = metrics.get("photonmap_http_head_timeouts_total", 0)
    result["cache_evictions"] = metrics.get("photonmap_cache_evictions_total", 0)
    result["builds"] = metrics.get("photonmap_builds_finished_total", 0)
    assert srv.stop() == 0
    result["temporaries"] = temporaries(srv.data_dir)
    return result


SECONDS = float(os.environ.get("PHOTONMAP_SOAK_SECONDS", "0"))


@pytest.mark.skipif(SECONDS <= 0, reason="set PHOTONMAP_SOAK_SECONDS (CTest service.soak does)")
@pytest.mark.time_limit(int(SECONDS) + 240 if SECONDS > 0 else 60)
def test_soak(start_server, cornell_bytes):
    result = soak(start_server, cornell_bytes, SECONDS)
    print(json.dumps(result, indent=1))
    assert not result["failures"], result["failures"]
    assert result["valid"].get(200, 0) > 0 and result["bad"], result
    assert result["peak_rss_mib"] * MiB < RSS_BUDGET, result
    assert not result["temporaries"], result["temporaries"]

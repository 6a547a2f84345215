"""A real photonmapd process for tests: started on a free 127.0.0.1 port
(--port 0; the bound port is read from its "listening on" line), with its own
data directory, and stopped with SIGTERM. Shared by tests/service and tests/load.
"""

from __future__ import annotations

import glob
import os
import queue
import re
import signal
import subprocess
import threading
import time
from pathlib import Path

import requests

REPO = Path(__file__).resolve().parents[2]
TIMEOUT = 60  # seconds: every single HTTP request of the tests


def find_photonmapd() -> Path | None:
    env = os.environ.get("PHOTONMAPD")
    if env:
        return Path(env)
    for preferred in (REPO / "build-service" / "service" / "photonmapd",):
        if os.access(preferred, os.X_OK):
            return preferred
    found = [Path(p) for p in glob.glob(str(REPO / "build*" / "service" / "photonmapd")) if os.access(p, os.X_OK)]
    return max(found, key=lambda p: p.stat().st_mtime) if found else None


def find_cli(photonmapd: Path | None) -> Path | None:
    env = os.environ.get("PHOTONMAP_CLI")
    if env:
        return Path(env)
    if photonmapd is None:
        return None
    cli = photonmapd.parent.parent / "libphotonmap" / "photonmap"
    return cli if os.access(cli, os.X_OK) else None


def find_scene(name: str = "cornell-glass") -> Path | None:
    for p in (REPO / "scenes" / name / f"{name}.gltf", Path(f"/work/shared/scenes/{name}/{name}.gltf")):
        if p.is_file():
            return p
    return None


def parse_metrics(text: str) -> dict[str, float]:
    """Prometheus text -> {"name{labels}": value}."""
    out = {}
    for line in text.splitlines():
        if not line or line.startswith("#"):
            continue
        name, _, value = line.rpartition(" ")
        out[name] = float(value)
    return out


class Photonmapd:
    def __init__(self, binary: Path, data_dir: Path, *args: str, log_dir: Path | None = None,
                 wrapper: list[str] | None = None):
        self.binary = Path(binary)
        self.wrapper = list(wrapper or [])  # e.g. setpriv ... to run as another user
        self.data_dir = Path(data_dir)
        self.args = [str(a) for a in args]
        self.proc: subprocess.Popen | None = None
        self.url = ""
        self.session = requests.Session()
        log_dir = Path(log_dir or self.data_dir.parent)
        self.log_path = log_dir / f"photonmapd-{self.data_dir.name}-{os.getpid()}-{id(self)}.log"

    # -- process -----------------------------------------------------------------
    def start(self, timeout: float = 30.0) -> "Photonmapd":
        cmd = [*self.wrapper, str(self.binary), "--host", "127.0.0.1", "--port", "0", "--data-dir", str(self.data_dir),
               "--no-web", *self.args]
        self.log = open(self.log_path, "ab")
        self.proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=self.log, stdin=subprocess.DEVNULL)
        lines: queue.Queue = queue.Queue()

        def pump():
            assert self.proc and self.proc.stdout
            for raw in self.proc.stdout:
                lines.put(raw.decode(errors="replace"))
            lines.put(None)

        threading.Thread(target=pump, daemon=True).start()
        deadline = time.monotonic() + timeout
        while True:
            try:
                line = lines.get(timeout=max(0.01, deadline - time.monotonic()))
            except queue.Empty:
                self.kill()
                raise RuntimeError(f"photonmapd did not start within {timeout} s\n{self.log_tail()}")
            if line is None:
                raise RuntimeError(f"photonmapd exited with {self.proc.wait()}\n{self.log_tail()}")
            m = re.match(r"listening on (http://\S+)", line)
            if m:
                self.url = m.group(1)
                return self

    def stop(self, sig: int = signal.SIGTERM, timeout: float = 30.0) -> int:
        """Sends `sig` and waits; returns the exit status (kills on timeout)."""
        if not self.proc:
            return 0
        # An idle keep-alive connection holds a server thread until its
        # keep-alive timeout; close ours so shutdown need not wait for it.
        self.session.close()
        if self.proc.poll() is None:
            self.proc.send_signal(sig)
        try:
            rc = self.proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.kill()
            raise RuntimeError(f"photonmapd did not exit within {timeout} s of signal {sig}\n{self.log_tail()}")
        self.log.close()
        return rc

    def kill(self) -> None:
        if self.proc and self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait(timeout=10)

    def log_tail(self, n: int = 30) -> str:
        try:
            return "\n".join(self.log_path.read_text(errors="replace").splitlines()[-n:])
        except OSError:
            return ""

    def __enter__(self) -> "Photonmapd":
        return self.start()

    def __exit__(self, *exc) -> None:
        if self.proc and self.proc.poll() is None:
            rc = self.stop()
            if exc[0] is None:
                assert rc == 0, f"photonmapd exited with {rc}\n{self.log_tail()}"

    # -- HTTP --------------------------------------------------------------------
    def request(self, method: str, path: str, **kw) -> requests.Response:
        kw.setdefault("timeout", TIMEOUT)
        return self.session.request(method, self.url + path, **kw)

    def get(self, path: str, **kw) -> requests.Response:
        return self.request("GET", path, **kw)

    def post(self, path: str, **kw) -> requests.Response:
        return self.request("POST", path, **kw)

    def upload(self, body: bytes, params: dict | None = None,
               content_type: str = "model/gltf+json") -> requests.Response:
        return self.post("/v1/scenes", data=body, params=params or {}, headers={"Content-Type": content_type})

    def metrics(self) -> dict[str, float]:
        r = self.get("/metrics")
        r.raise_for_status()
        return parse_metrics(r.text)

    def metric(self, name: str) -> float:
        return self.metrics().get(name, 0.0)

    def scene(self, scene_id: str) -> dict:
        r = self.get(f"/v1/scenes/{scene_id}")
        r.raise_for_status()
        return r.json()

    def wait_ready(self, scene_id: str, timeout: float = 60.0) -> dict:
        deadline = time.monotonic() + timeout
        while True:
            s = self.scene(scene_id)
            if s["status"] == "ready":
                return s
            if s["status"] == "failed":
                raise AssertionError(f"build failed: {s.get('error')}")
            if time.monotonic() > deadline:
                raise AssertionError(f"scene {scene_id} not ready after {timeout} s: {s['status']} {s['progress']}")
            time.sleep(0.05)

    def healthy(self) -> bool:
        r = self.get("/healthz", timeout=10)
        return r.status_code == 200 and r.json().get("status") == "ok"

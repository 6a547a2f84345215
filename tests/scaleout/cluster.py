"""A loopback scale-out setup for tests and measurements: N real photonmapd
replicas sharing one data directory behind a real HAProxy running
deploy/haproxy/haproxy.cfg (its server lines replaced by the replicas' ports)."""

from __future__ import annotations

import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import requests

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
sys.path.insert(0, str(REPO / "tests" / "service"))
sys.path.insert(0, str(REPO / "clients" / "python" / "src"))

from photonmapd_process import Photonmapd, find_photonmapd, parse_metrics  # noqa: E402

HAPROXY_CFG = REPO / "deploy" / "haproxy" / "haproxy.cfg"
REPLICA_FLAGS = ("--quiet", "--no-build-on-upload", "--drain-seconds", "20", "--render-threads", "1")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def haproxy_config(servers: list[tuple[str, int]]) -> str:
    """deploy/haproxy/haproxy.cfg with `server` lines for these (name, port)."""
    lines = [ln for ln in HAPROXY_CFG.read_text().splitlines() if not re.match(r"\s*server\s", ln)]
    lines += [f"    server {name} 127.0.0.1:{port} check" for name, port in servers]
    return "\n".join(lines) + "\n"


class HAProxy:
    def __init__(self, workdir: Path, servers: list[tuple[str, int]]):
        self.workdir = Path(workdir)
        self.port = free_port()
        self.url = f"http://127.0.0.1:{self.port}"
        # Unix socket paths are limited to 107 bytes: keep it short, not under workdir.
        self.socket = Path(tempfile.mkdtemp(prefix="pmh-")) / "s"
        self.cfg = self.workdir / f"haproxy-{self.port}.cfg"
        self.cfg.write_text(haproxy_config(servers))
        self.log = open(self.workdir / f"haproxy-{self.port}.log", "ab")
        env = {**os.environ, "PM_HAPROXY_BIND": f"127.0.0.1:{self.port}", "PM_HAPROXY_SOCKET": str(self.socket)}
        self.proc = subprocess.Popen([shutil.which("haproxy") or "haproxy", "-db", "-f", str(self.cfg)],
                                     stdout=self.log, stderr=self.log, stdin=subprocess.DEVNULL, env=env)
        self.session = requests.Session()

    def admin(self, command: str) -> str:
        with socket.socket(socket.AF_UNIX) as s:
            s.settimeout(5)
            s.connect(str(self.socket))
            s.sendall(command.encode() + b"\n")
            out = b""
            while chunk := s.recv(65536):
                out += chunk
        return out.decode()

    def server_states(self) -> dict[str, bool]:
        """server name -> UP (from `show stat`)."""
        out = {}
        for line in self.admin("show stat").splitlines():
            f = line.split(",")
            if len(f) > 17 and f[0] == "photonmapd" and f[1] not in ("FRONTEND", "BACKEND"):
                out[f[1]] = f[17].startswith("UP")
        return out

    def wait_states(self, want: dict[str, bool], timeout: float = 20.0) -> None:
        deadline = time.monotonic() + timeout
        while True:
            try:
                states = self.server_states()
                if all(states.get(k) == v for k, v in want.items()):
                    return
            except OSError:
                states = {}
            if time.monotonic() > deadline:
                raise AssertionError(f"haproxy servers {states}, wanted {want}")
            time.sleep(0.1)

    def get(self, path: str, **kw) -> requests.Response:
        kw.setdefault("timeout", 60)
        return self.session.get(self.url + path, **kw)

    def post(self, path: str, **kw) -> requests.Response:
        kw.setdefault("timeout", 60)
        return self.session.post(self.url + path, **kw)

    def stop(self) -> None:
        self.session.close()
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGUSR1)  # soft stop
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(timeout=10)
        self.log.close()
        shutil.rmtree(self.socket.parent, ignore_errors=True)


class Cluster:
    """`replicas` photonmapd on one data directory + one HAProxy in front."""

    def __init__(self, binary: Path, workdir: Path, replicas: int = 3, flags=REPLICA_FLAGS):
        self.binary, self.workdir, self.flags = Path(binary), Path(workdir), tuple(flags)
        self.data = self.workdir / "data"
        self.replicas: dict[str, Photonmapd] = {}
        self.proxies: list[HAProxy] = []
        for i in range(replicas):
            self.add_replica()
        self.proxy = self.start_proxy()

    def add_replica(self) -> str:
        name = f"pm{len(self.replicas) + 1}"
        # A fixed port (a later --port overrides the harness's --port 0), so
        # that the proxy's server line stays valid across a restart.
        port = free_port()
        srv = Photonmapd(self.binary, self.data, *self.flags, "--port", str(port), log_dir=self.workdir)
        srv.log_path = self.workdir / f"{name}.log"
        srv.start()
        self.replicas[name] = srv
        return name

    def start_proxy(self) -> HAProxy:
        p = HAProxy(self.workdir, [(n, int(r.url.rsplit(":", 1)[1])) for n, r in self.replicas.items()])
        self.proxies.append(p)
        p.wait_states({n: True for n in self.replicas})
        return p

    def metrics_sum(self, name: str) -> float:
        total = 0.0
        for srv in self.replicas.values():
            if srv.proc and srv.proc.poll() is None:
                total += parse_metrics(srv.get("/metrics").text).get(name, 0.0)
        return total

    def close(self) -> None:
        for p in self.proxies:
            p.stop()
        for srv in self.replicas.values():
            if srv.proc and srv.proc.poll() is None:
                srv.stop(signal.SIGINT)

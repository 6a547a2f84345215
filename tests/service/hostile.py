"""Helpers of the hostile-client tests: raw sockets to 127.0.0.1 (requests
cannot send a broken request), the server's peak RSS from /proc, and bounded
slow clients. Every loop here is bounded in count and time."""

from __future__ import annotations

import socket
import threading
import time
from urllib.parse import urlparse

MiB = 1 << 20


def peak_rss(srv) -> int:
    """VmHWM of the server process: the most resident memory it ever had, bytes."""
    with open(f"/proc/{srv.proc.pid}/status") as f:
        for line in f:
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) * 1024
    raise AssertionError("no VmHWM in /proc status")


def current_rss(srv) -> int:
    with open(f"/proc/{srv.proc.pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) * 1024
    raise AssertionError("no VmRSS in /proc status")


def address(srv) -> tuple[str, int]:
    u = urlparse(srv.url)
    return u.hostname, u.port


def connect(srv, timeout: float = 10.0) -> socket.socket:
    s = socket.create_connection(address(srv), timeout=timeout)
    s.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
    return s


def read_response(s: socket.socket, timeout: float = 10.0, limit: int = 4 * MiB) -> tuple[int, dict, bytes]:
    """Reads one HTTP response (status, lower-case headers, body) within `timeout` s."""
    s.settimeout(timeout)
    data = b""
    deadline = time.monotonic() + timeout
    while b"\r\n\r\n" not in data:
        if time.monotonic() > deadline or len(data) > limit:
            raise TimeoutError(f"no complete response head within {timeout} s: {data[:200]!r}")
        chunk = s.recv(65536)
        if not chunk:
            raise ConnectionError(f"closed before a response: {data[:200]!r}")
        data += chunk
    head, _, body = data.partition(b"\r\n\r\n")
    lines = head.decode("latin-1").split("\r\n")
    status = int(lines[0].split()[1])
    headers = {}
    for line in lines[1:]:
        k, _, v = line.partition(":")
        headers[k.strip().lower()] = v.strip()
    n = int(headers.get("content-length", "0"))
    while len(body) < n and len(body) < limit:
        if time.monotonic() > deadline:
            raise TimeoutError("body incomplete")
        chunk = s.recv(65536)
        if not chunk:
            break
        body += chunk
    return status, headers, body


def raw_request(srv, head: bytes, body: bytes = b"", timeout: float = 10.0) -> tuple[int, dict, bytes]:
    with connect(srv, timeout) as s:
        s.sendall(head + body)
        return read_response(s, timeout)


class SlowClients:
    """`n` connections that each send a request line and then one header line
    every `interval` s, never finishing the head; stopped (closed) on exit.
    Records when the server closed each of them."""

    def __init__(self, srv, n: int, interval: float = 1.0, max_seconds: float = 60.0):
        self.srv, self.n, self.interval, self.max_seconds = srv, n, interval, max_seconds
        self.stop = threading.Event()
        self.closed_after: list[float] = []
        self.threads: list[threading.Thread] = []
        self.lock = threading.Lock()
        self.connected = 0

    def _run(self, i: int) -> None:
        t0 = time.monotonic()
        try:
            s = connect(self.srv)
        except OSError:
            return
        try:
            s.sendall(b"GET /healthz HTTP/1.1\r\nHost: x\r\n")
            with self.lock:
                self.connected += 1
            k = 0
            while not self.stop.is_set() and time.monotonic() - t0 < self.max_seconds:
                s.sendall(f"X-Slow-{k}: {i}\r\n".encode())
                k += 1
                if self.stop.wait(self.interval):
                    break
        except OSError:
            with self.lock:
                self.closed_after.append(time.monotonic() - t0)
        finally:
            s.close()

    def __enter__(self) -> "SlowClients":
        for i in range(self.n):
            t = threading.Thread(target=self._run, args=(i,), daemon=True)
            t.start()
            self.threads.append(t)
        deadline = time.monotonic() + 15  # let them all connect and start trickling
        while self.connected < self.n and time.monotonic() < deadline:
            time.sleep(0.05)
        time.sleep(0.3)  # and the server accept them
        return self

    def __exit__(self, *exc) -> None:
        self.stop.set()
        for t in self.threads:
            t.join(10)


def healthz_latency(srv, timeout: float) -> float:
    """Seconds until /healthz answered 200 on a fresh connection (raises past `timeout`)."""
    t0 = time.monotonic()
    status, _, _ = raw_request(srv, b"GET /healthz HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n", timeout=timeout)
    assert status == 200, status
    return time.monotonic() - t0

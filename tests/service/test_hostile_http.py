"""The HTTP layer under hostile clients: each test repeats one attack against
a real photonmapd on 127.0.0.1 and asserts the answer and the server's peak
RSS (VmHWM) against a stated budget. Budgets are far below what a server
without the defence reaches (hundreds of MB) and far above what photonmapd
needs, so they fail on the attack, not on noise."""

from __future__ import annotations

import gzip
import signal
import socket
import threading
import time
import zlib
from pathlib import Path

import pytest
import requests

from conftest import assert_error
from hostile import (MiB, SlowClients, address, connect, healthz_latency, peak_rss, raw_request,
                     read_response)

REPO = Path(__file__).resolve().parents[2]

# The server's own footprint is ~30 MiB; every budget below leaves room for it.
SMALL_BUDGET = 128 * MiB
DEFAULT_LIMITS_BUDGET = 512 * MiB  # no single request above this at the default limits


def gzip_bomb(expanded: int) -> bytes:
    z = zlib.compressobj(9, zlib.DEFLATED, 31)  # gzip framing
    block = bytes(MiB)
    parts = [z.compress(block) for _ in range(expanded // MiB)]
    parts.append(z.flush())
    return b"".join(parts)


# -- compressed bodies ---------------------------------------------------------------
def test_gzip_bomb_stops_at_the_body_limit(start_server):
    """A 291 KB gzip body expanding to 300 MB: 413 once the decompressed bytes pass
    the limit, not after inflating it all."""
    srv = start_server("--max-body-bytes", "1M")
    bomb = gzip_bomb(300 * MiB)
    assert len(bomb) < 400_000
    r = srv.post("/v1/scenes", data=bomb,
                 headers={"Content-Type": "model/gltf+json", "Content-Encoding": "gzip"})
    assert_error(r, 413, "payload_too_large")
    peak = peak_rss(srv)
    print(f"gzip bomb: peak RSS {peak / MiB:.1f} MiB")
    assert peak < SMALL_BUDGET, f"peak RSS {peak / MiB:.0f} MiB"
    # A small gzip upload within the limit still works (decompressed as a stream).
    r = srv.post("/v1/scenes", data=gzip.compress(b"{}"),
                 headers={"Content-Type": "model/gltf+json", "Content-Encoding": "gzip"})
    assert r.status_code == 422, r.text  # decoded, then refused as an invalid glTF
    assert srv.healthy()


# -- chunked bodies ------------------------------------------------------------------
def send_chunked(srv, total: int, chunk: int = MiB, path: str = "/v1/scenes") -> tuple[int, dict, bytes]:
    """Streams `total` bytes chunked; stops sending when the server answers or closes."""
    s = connect(srv, timeout=30)
    try:
        s.sendall(f"POST {path} HTTP/1.1\r\nHost: x\r\nContent-Type: model/gltf+json\r\n"
                  "Transfer-Encoding: chunked\r\n\r\n".encode())
        block = f"{chunk:x}\r\n".encode() + b" " * chunk + b"\r\n"
        sent = 0
        try:
            while sent < total:
                s.sendall(block)
                sent += chunk
            s.sendall(b"0\r\n\r\n")
        except OSError:
            pass  # the server stopped reading and closed: the answer is waiting
        return read_response(s, timeout=30)
    finally:
        s.close()


def test_chunked_body_stops_at_the_limit(start_server):
    """300 MB chunked: 413 as the limit is passed, without holding the body whole."""
    srv = start_server("--max-body-bytes", "8M")
    status, _, body = send_chunked(srv, 300 * MiB)
    assert status == 413, body[:300]
    peak = peak_rss(srv)
    print(f"chunked 300 MB at an 8 MiB limit: peak RSS {peak / MiB:.1f} MiB")
    assert peak < SMALL_BUDGET, f"peak RSS {peak / MiB:.0f} MiB"
    assert srv.healthy()


def test_chunked_body_at_the_default_limit_stays_under_512_mib(start_server):
    srv = start_server()
    status, _, body = send_chunked(srv, 300 * MiB)
    assert status == 413, body[:300]
    peak = peak_rss(srv)
    print(f"chunked 300 MB at the default limit: peak RSS {peak / MiB:.1f} MiB")
    assert peak < DEFAULT_LIMITS_BUDGET, f"peak RSS {peak / MiB:.0f} MiB"


# -- framing headers -----------------------------------------------------------------
@pytest.mark.parametrize("length,status", [
    ("99999999999999999999999", 400),  # does not fit 64 bits
    ("-1", 400),
    ("12abc", 400),
    ("1000000000000", 413),            # 1 TB announced, nothing sent
])
def test_absurd_content_length_is_answered_at_once(start_server, length, status):
    """An absurd or negative Content-Length is answered at once, not left waiting."""
    srv = start_server()
    t0 = time.monotonic()
    got, _, body = raw_request(srv, f"POST /v1/scenes HTTP/1.1\r\nHost: x\r\nContent-Type: model/gltf+json\r\n"
                                    f"Content-Length: {length}\r\n\r\n".encode(), timeout=15)
    assert got == status, body[:300]
    assert time.monotonic() - t0 < 15


def test_put_without_a_body_is_answered(start_server):
    """A PUT without Content-Length is an empty body, answered at once (not after the
    120 s read timeout spent waiting for a body)."""
    srv = start_server()
    status, _, body = raw_request(srv, b"PUT /v1/scenes HTTP/1.1\r\nHost: x\r\n\r\n", timeout=15)
    assert status == 405, body[:300]
    status, _, body = raw_request(srv, b"POST /v1/scenes HTTP/1.1\r\nHost: x\r\n"
                                       b"Content-Type: model/gltf+json\r\n\r\n", timeout=15)
    assert status == 422 and b"empty" in body, body[:300]


def test_unsupported_transfer_and_content_encoding(start_server):
    srv = start_server()
    status, _, _ = raw_request(srv, b"POST /v1/scenes HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: gzip, chunked\r\n\r\n")
    assert status == 501
    status, _, _ = raw_request(srv, b"POST /v1/scenes HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n"
                                    b"Content-Length: 5\r\n\r\n")
    assert status == 400
    r = srv.post("/v1/scenes", data=b"{}", headers={"Content-Type": "model/gltf+json", "Content-Encoding": "zstd"})
    assert_error(r, 415, "unsupported_media_type")


# -- slow clients --------------------------------------------------------------------
@pytest.mark.time_limit(90)
def test_forty_slow_clients_do_not_starve_healthz(start_server):
    """40 clients trickling header lines, each sending a byte before every read
    timeout, must not pin every HTTP thread: /healthz keeps answering."""
    srv = start_server()
    with SlowClients(srv, 40, interval=1.0, max_seconds=30):
        latencies = [healthz_latency(srv, timeout=10) for _ in range(5)]
        print(f"/healthz with 40 slow clients: latencies {[round(x, 3) for x in latencies]} s")
        # A correctness bound (it answers at all, before a generous deadline), not a benchmark.
        assert max(latencies) < 10
    assert peak_rss(srv) < SMALL_BUDGET


@pytest.mark.time_limit(60)
def test_slow_heads_are_cut_at_the_head_timeout(start_server):
    srv = start_server("--head-timeout", "2")
    with SlowClients(srv, 10, interval=0.5, max_seconds=20) as slow:
        deadline = time.monotonic() + 15
        while len(slow.closed_after) < 10 and time.monotonic() < deadline:
            time.sleep(0.2)
        closed = sorted(slow.closed_after)
    assert len(closed) == 10, closed
    assert closed[-1] < 10, closed  # 2 s head timeout + the watchdog's tick + one send to notice
    m = srv.metrics()
    assert m.get("photonmap_http_head_timeouts_total", 0) >= 10, m


@pytest.mark.time_limit(60)
def test_full_pool_evicts_the_slowest_head(start_server):
    srv = start_server("--http-threads", "8", "--head-timeout", "30")
    with SlowClients(srv, 12, interval=1.0, max_seconds=20) as slow:
        latency = healthz_latency(srv, timeout=10)
        evictions = srv.metric("photonmap_http_evictions_total")
        print(f"8 threads, 12 slow clients: /healthz in {latency:.3f} s, {evictions} evictions, "
              f"slow clients closed: {len(slow.closed_after)}")
        assert latency < 10
    assert evictions >= 4, evictions  # 12 slow + /healthz on 8 threads


@pytest.mark.time_limit(60)
def test_sigterm_is_not_delayed_by_an_unfinished_header(start_server):
    """An unfinished request head must not delay SIGTERM by the 120 s read timeout."""
    srv = start_server()
    s = connect(srv)
    s.sendall(b"GET /healthz HTTP/1.1\r\nHost: x\r\nX-Partial: ")
    time.sleep(0.3)
    t0 = time.monotonic()
    assert srv.stop(signal.SIGTERM, timeout=30) == 0
    took = time.monotonic() - t0
    print(f"SIGTERM with an unfinished header: exited after {took:.2f} s")
    assert took < 10
    s.close()


# -- Range -------------------------------------------------------------------------
@pytest.mark.time_limit(60)
def test_many_ranges_on_a_static_file_are_refused(start_server):
    """2600 ranges of /app.js would return tens of MB per request (and eight at once
    near a GB of memory): several ranges are refused with 416."""
    web = REPO / "clients" / "web"
    if not (web / "app.js").is_file():
        pytest.skip("clients/web/app.js not found")
    srv = start_server("--web-dir", str(web))
    header = "bytes=" + ",".join(["0-"] * 2600)
    results = []

    def attack():
        results.append(requests.get(srv.url + "/app.js", headers={"Range": header}, timeout=60))

    threads = [threading.Thread(target=attack) for _ in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(60)
    assert len(results) == 8
    for r in results:
        assert r.status_code == 416, (r.status_code, len(r.content))
        assert len(r.content) < 4096
    peak = peak_rss(srv)
    print(f"8 x 2600 ranges: peak RSS {peak / MiB:.1f} MiB")
    assert peak < SMALL_BUDGET
    one = requests.get(srv.url + "/app.js", headers={"Range": "bytes=0-9"}, timeout=10)
    assert one.status_code == 206 and len(one.content) == 10


def test_range_on_api_responses_is_ignored(start_server):
    """A Range header on an API response is ignored: 200 with the whole body."""
    srv = start_server()
    r = srv.get("/healthz", headers={"Range": "bytes=0-3"})
    assert r.status_code == 200 and r.json()["status"] == "ok", r.content
    r = srv.get("/v1/scenes", headers={"Range": "bytes=0-3,5-9"})
    assert r.status_code == 200 and r.json() == {"scenes": []}, r.content
    assert r.headers.get("Accept-Ranges") == "none"


# -- parameters, forms, logs, error codes -------------------------------------------
def test_identical_duplicate_parameter_is_refused(server, cornell_id):
    """width=32&width=32 is refused, naming the parameter (httplib alone drops repeated
    identical pairs)."""
    r = server.get(f"/v1/scenes/{cornell_id}/frame?width=32&width=32&height=32&spp=1")
    assert_error(r, 400, "bad_request", "width")


def test_form_upload_is_415(start_server):
    """A form-urlencoded upload is 415, not httplib's 413 of its 8 KB form limit."""
    srv = start_server()
    r = srv.post("/v1/scenes", data={"a": "x" * 20000})
    assert_error(r, 415, "unsupported_media_type")
    r = srv.post("/v1/scenes", files={"scene": ("a.gltf", b"{}")})
    assert_error(r, 415, "unsupported_media_type")


def test_access_log_escapes_control_characters(binary, tmp_path):
    """A request path cannot inject log lines or terminal escapes: they are logged as \\xNN."""
    from photonmapd_process import Photonmapd
    srv = Photonmapd(binary, tmp_path / "d", log_dir=tmp_path).start()
    try:
        r = srv.get("/v1/x%0d%0aphotonmapd: FORGED%1b[31m")
        assert r.status_code == 404
    finally:
        assert srv.stop() == 0
    log = srv.log_path.read_bytes()
    assert b"\x1b" not in log
    assert not any(line.startswith(b"photonmapd: FORGED") for line in log.splitlines()), log[-500:]
    assert b"\\x0d\\x0aphotonmapd: FORGED\\x1b[31m" in log, log[-500:]


def test_http_layer_errors_have_their_own_code(start_server):
    """A 9000-byte request line is 414 with code uri_too_long, not bad_request."""
    srv = start_server()
    status, _, body = raw_request(srv, b"GET /" + b"a" * 9000 + b" HTTP/1.1\r\nHost: x\r\n\r\n")
    assert status == 414
    assert b'"uri_too_long"' in body and b"8192" in body, body
    status, _, body = raw_request(srv, b"GARBAGE\r\n\r\n")
    assert status == 400 and b"malformed request" in body, body


@pytest.mark.time_limit(60)
def test_endless_request_line_is_cut_at_the_head_limit(start_server):
    """httplib 0.11 grows a line without '\\n' without bound: 200 MB of it stays 200 MB
    unless the head is limited (64 KiB)."""
    srv = start_server()
    s = connect(srv, timeout=30)
    sent = 0
    try:
        s.sendall(b"GET /")
        block = b"a" * MiB
        while sent < 200 * MiB:
            s.sendall(block)
            sent += MiB
    except OSError:
        pass
    finally:
        s.close()
    peak = peak_rss(srv)
    print(f"request line of {sent / MiB:.0f} MiB sent before the server closed: peak RSS {peak / MiB:.1f} MiB")
    assert sent < 200 * MiB, "the server kept reading"
    assert peak < SMALL_BUDGET
    assert srv.metric("photonmap_http_head_overflows_total") >= 1
    assert srv.healthy()

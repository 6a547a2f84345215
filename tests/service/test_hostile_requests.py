"""Requests under hostile tenants: many large bodies at once (no global budget
for bodies in flight), names that are not clean UTF-8, framing headers a
proxy could read differently (Transfer-Encoding with a space, twice),
pipelined requests, a second daemon on the same port, and light intensities
that overflow to +Inf. Each runs against a real photonmapd on 127.0.0.1."""

from __future__ import annotations

import subprocess
import threading
import time

import pytest

from conftest import SMALL_PHOTONS, assert_error
from gltf_inputs import instanced_mesh, to_bytes
from hostile import MiB, address, connect, healthz_latency, peak_rss, raw_request, read_response


# -- bodies in flight --------------------------------------------------------------------
@pytest.mark.time_limit(180)
def test_bodies_in_flight_have_a_global_budget(start_server):
    """32 simultaneous 48 MiB uploads: past --max-body-bytes-in-flight the rest get 503 before
    their bodies are read, and /healthz stays quick."""
    srv = start_server("--max-body-bytes", "48M", "--max-body-bytes-in-flight", "128M")
    n, size = 32, 48 * MiB
    head = (f"POST /v1/scenes HTTP/1.1\r\nHost: x\r\nContent-Type: model/gltf+json\r\n"
            f"Content-Length: {size}\r\n\r\n").encode()
    results: list[tuple[int, float]] = []
    lock = threading.Lock()
    go = threading.Event()

    def client():
        s = connect(srv, timeout=60)
        try:
            go.wait(10)
            t0 = time.monotonic()
            s.sendall(head)
            s.setblocking(False)
            sent, block = 0, b" " * MiB
            status = None
            deadline = time.monotonic() + 90
            while status is None and time.monotonic() < deadline:
                try:
                    peek = s.recv(1, 2)  # MSG_PEEK: an answer is waiting
                    if peek:
                        s.setblocking(True)
                        status, _, _ = read_response(s, timeout=30)
                        break
                except BlockingIOError:
                    pass
                if sent < size:
                    try:
                        sent += s.send(block[: min(MiB, size - sent)])
                    except BlockingIOError:
                        time.sleep(0.005)
                    except OSError:
                        s.setblocking(True)
                        status, _, _ = read_response(s, timeout=30)
                else:
                    time.sleep(0.01)
            with lock:
                results.append((status or 0, time.monotonic() - t0, sent))
        except OSError:
            with lock:
                results.append((-1, 0.0, 0))
        finally:
            s.close()

    threads = [threading.Thread(target=client, daemon=True) for _ in range(n)]
    for t in threads:
        t.start()
    time.sleep(0.3)
    go.set()
    time.sleep(0.5)
    latency = healthz_latency(srv, timeout=10)
    for t in threads:
        t.join(120)
    peak = peak_rss(srv)
    busy = [r for r in results if r[0] == 503]
    quick = [r for r in busy if r[2] < 8 * MiB]
    print(f"32 x 48 MiB: statuses {sorted(r[0] for r in results)}, peak RSS {peak / MiB:.0f} MiB, "
          f"/healthz {latency:.3f} s, 503 before 8 MiB sent: {len(quick)}")
    assert len(results) == n
    assert len(busy) >= n - 4, sorted(r[0] for r in results)
    assert len(quick) >= len(busy) - 2, "the 503 'busy' came only after the body was read"
    assert peak < 512 * MiB
    assert latency < 1.0
    assert srv.healthy()


# -- names ---------------------------------------------------------------------------
@pytest.mark.parametrize("raw", ["%ff%fe", "%c0%af", "a%e2%80%aeb", "a%c2%85b", "%ed%a0%80"])
def test_names_that_are_not_clean_utf8_are_400_before_loading(start_server, cornell_bytes, raw):
    """name=%ff%fe (invalid UTF-8), NEL or a bidi override: 400 naming `name`, before the scene is loaded."""
    srv = start_server()
    r = srv.post(f"/v1/scenes?name={raw}&global_photons=20000&caustic_photons=50000", data=cornell_bytes,
                 headers={"Content-Type": "model/gltf+json"})
    assert_error(r, 400, "bad_request", "name")
    assert srv.metric("photonmap_scene_loads_total") == 0
    assert srv.get("/v1/scenes").json() == {"scenes": []}


def test_a_clean_unicode_name_is_kept(start_server, cornell_bytes):
    srv = start_server()
    r = srv.upload(cornell_bytes, {**SMALL_PHOTONS, "name": "Kästchen – 箱"})
    assert r.status_code == 202 and r.json()["name"] == "Kästchen – 箱", r.text


# -- framing -------------------------------------------------------------------------
@pytest.mark.parametrize("te", [b"Transfer-Encoding : chunked\r\n",
                                b"Transfer-Encoding: chunked\r\nTransfer-Encoding: chunked\r\n",
                                b"Transfer-Encoding: identity\r\nTransfer-Encoding: chunked\r\n",
                                b"Content-Length : 5\r\n"])
def test_ambiguous_framing_headers_are_400(start_server, te):
    """'Transfer-Encoding : chunked' (space before the colon) and two Transfer-Encoding
    headers: 400, and the connection is closed (RFC 9112)."""
    srv = start_server()
    head = b"POST /v1/scenes HTTP/1.1\r\nHost: x\r\nContent-Type: model/gltf+json\r\n" + te + b"\r\n"
    status, headers, body = raw_request(srv, head, b"5\r\nhello\r\n0\r\n\r\n")
    assert status == 400, (status, body[:200])
    assert headers.get("connection") == "close"
    assert srv.healthy()


# -- pipelining ----------------------------------------------------------------------
def _responses(s, expected: int, timeout: float) -> list[int]:
    """Statuses of up to `expected` responses read from one buffered stream
    (a read may hold several responses); stops at `Connection: close`."""
    out, data = [], b""
    deadline = time.monotonic() + timeout
    while len(out) < expected and time.monotonic() < deadline:
        head_end = data.find(b"\r\n\r\n")
        if head_end >= 0:
            head = data[:head_end].decode("latin-1").split("\r\n")
            headers = {k.strip().lower(): v.strip() for k, _, v in (line.partition(":") for line in head[1:])}
            n = int(headers.get("content-length", "0"))
            if len(data) >= head_end + 4 + n:
                out.append(int(head[0].split()[1]))
                data = data[head_end + 4 + n:]
                if headers.get("connection") == "close":
                    break
                continue
        s.settimeout(max(0.05, deadline - time.monotonic()))
        try:
            chunk = s.recv(65536)
        except (TimeoutError, OSError):
            break
        if not chunk:
            break
        data += chunk
    return out


def test_pipelined_requests_are_all_answered_or_the_connection_closed(start_server):
    """3 requests in one write: each is answered in order, and the connection does
    not linger until the keep-alive timeout."""
    srv = start_server("--keep-alive-timeout", "10")
    req = b"GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n"
    with connect(srv) as s:
        t0 = time.monotonic()
        s.sendall(req * 3)
        got = _responses(s, 3, timeout=3)
        took = time.monotonic() - t0
        closed = False
        if len(got) < 3:
            s.settimeout(1.0)
            try:
                closed = s.recv(1) == b""
            except (TimeoutError, OSError):
                closed = False
    print(f"3 pipelined: {got} in {took:.2f} s, closed={closed}")
    assert got and all(g == 200 for g in got)
    assert len(got) == 3 or closed, f"{len(got)} of 3 answered and the connection left open"


def test_requests_split_across_writes_are_parsed_whole(start_server):
    """A request whose head, body and successor arrive split across writes is parsed
    whole: 404, 200, 200."""
    srv = start_server()
    parts = [b"POST /v1/scenes/0123456789abcdef/paths HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
             b"Content-Length: 2\r\n\r", b"\n{", b"}GET /healthz HT", b"TP/1.1\r\nHost: x\r\n\r\nGET /v1/scenes HTTP/1.1\r\n",
             b"Host: x\r\n\r\n"]
    with connect(srv) as s:
        for part in parts:
            s.sendall(part)
            time.sleep(0.05)
        assert _responses(s, 3, timeout=5) == [404, 200, 200]


# -- one listener per port -----------------------------------------------------------
def test_a_second_daemon_on_the_same_port_fails(start_server, binary, tmp_path):
    """A second photonmapd on a port in use exits 1 (no SO_REUSEPORT), so the kernel
    never splits connections between two daemons."""
    srv = start_server()
    _, port = address(srv)
    p = subprocess.Popen([str(binary), "--host", "127.0.0.1", "--port", str(port), "--data-dir",
                          str(tmp_path / "second"), "--no-web", "--quiet"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        out, err = p.communicate(timeout=15)
    except subprocess.TimeoutExpired:
        p.kill()
        out, err = p.communicate(timeout=10)
        pytest.fail(f"the second daemon kept running: {out!r}")
    assert p.returncode != 0
    assert b"listening" not in out
    assert b"in use" in err, err


# -- light intensity -----------------------------------------------------------------
@pytest.mark.parametrize("intensity", [2e38, 3.4e38, 1e30])
def test_light_intensity_that_overflows_is_422(start_server, intensity):
    """A light intensity whose photons would overflow (2e38-3.4e38) is refused with 422."""
    srv = start_server()
    doc = instanced_mesh(8, 1)
    doc["extensions"]["KHR_lights_punctual"]["lights"][0]["intensity"] = intensity
    r = srv.upload(to_bytes(doc), SMALL_PHOTONS)
    assert_error(r, 422, "invalid_scene", "lights[0].intensity")

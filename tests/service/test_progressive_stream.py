"""Progressive frames against the real photonmapd: the multipart stream of
refinements (progressive=1), its cancellation when the client leaves, its
turns in the render queue, converged frames (quality=converge) and the
parameters' errors.

Every loop is bounded and no timing is asserted tighter than generous bounds:
the machine is shared."""

from __future__ import annotations

import struct
import time

import pytest
import requests

from conftest import SMALL_FRAME, SMALL_PHOTONS, assert_error

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def png_size(data: bytes) -> tuple[int, int]:
    assert data[:8] == PNG_MAGIC, data[:16]
    return struct.unpack(">II", data[16:24])


def boundary_of(content_type: str) -> str:
    kind, _, rest = content_type.partition(";")
    assert kind.strip() == "multipart/x-mixed-replace", content_type
    for p in rest.split(";"):
        k, _, v = p.strip().partition("=")
        if k == "boundary":
            return v.strip('"')
    raise AssertionError(f"no boundary in {content_type!r}")


def parts(response: requests.Response, limit: int = 1000):
    """(headers, body) of each part of a multipart/x-mixed-replace response,
    read as they arrive, by each part's Content-Length; at most `limit`."""
    delim = b"--" + boundary_of(response.headers["Content-Type"]).encode()
    chunks = response.iter_content(chunk_size=None)
    buf = bytearray()

    def more() -> bool:
        for chunk in chunks:
            if chunk:
                buf.extend(chunk)
                return True
        return False

    for _ in range(limit):
        while not (buf.find(delim) >= 0 and len(buf) >= buf.find(delim) + len(delim) + 2):
            if not more():
                return
        del buf[:buf.find(delim) + len(delim)]
        if buf.startswith(b"--"):
            return
        while buf.find(b"\r\n\r\n") < 0:
            assert more(), "the stream ended inside a part's headers"
        end = buf.find(b"\r\n\r\n")
        headers = {}
        for line in bytes(buf[:end]).decode("latin-1").split("\r\n"):
            k, sep, v = line.partition(":")
            if sep:
                headers[k.strip().lower()] = v.strip()
        del buf[:end + 4]
        n = int(headers["content-length"])
        while len(buf) < n:
            assert more(), "the stream ended inside a part's image"
        body = bytes(buf[:n])
        del buf[:n]
        yield headers, body


def stream(srv, sid: str, **params) -> requests.Response:
    q = {**SMALL_FRAME, "progressive": 1, **params}
    r = srv.get(f"/v1/scenes/{sid}/frame", params=q, stream=True, timeout=60)
    assert r.status_code == 200, r.text[:400]
    return r


@pytest.fixture
def one_worker(start_server, cornell_bytes):
    """A server with one render worker and the small Cornell box built."""
    srv = start_server("--render-threads", "1")
    r = srv.upload(cornell_bytes, SMALL_PHOTONS)
    assert r.status_code in (200, 202), r.text
    sid = r.json()["id"]
    srv.wait_ready(sid)
    return srv, sid


@pytest.mark.time_limit(180)
def test_stream_refines_pass_by_pass(one_worker):
    srv, sid = one_worker
    t0 = time.monotonic()
    r = stream(srv, sid, max_passes=6, time_budget=60)
    assert r.headers["Cache-Control"] == "no-store"
    assert r.headers["X-Photonmap-Cache"] == "hit"
    assert float(r.headers["X-Photonmap-Time-Budget"]) == pytest.approx(60.0)
    got = []
    for headers, body in parts(r):
        got.append((headers, body))
        if len(got) == 1:
            first_s = time.monotonic() - t0
    r.close()
    assert len(got) >= 2, [h for h, _ in got]
    passes = [int(h["x-photonmap-pass"]) for h, _ in got]
    assert passes == sorted(set(passes)), passes           # increasing, each once
    assert passes[0] == 1 and passes[-1] == 6, passes
    for h, body in got:
        assert h["content-type"] == "image/png"
        assert png_size(body) == (SMALL_FRAME["width"], SMALL_FRAME["height"])
        noise, photon_map = (float(p.split("=")[1]) for p in h["x-photonmap-error-parts"].split(","))
        assert float(h["x-photonmap-error"]) == pytest.approx((noise ** 2 + photon_map ** 2) ** 0.5, rel=1e-3,
                                                              abs=1e-5)
        assert float(h["x-photonmap-elapsed-seconds"]) >= 0.0
    # Only the last part says what stopped the passes.
    assert [("x-photonmap-stopped-by" in h) for h, _ in got] == [False] * (len(got) - 1) + [True]
    assert got[-1][0]["x-photonmap-stopped-by"] == "max_passes"
    errors = [float(h["x-photonmap-error"]) for h, _ in got]
    assert errors[-1] <= errors[0] * 1.1, errors          # the mean of six passes is no worse than one
    elapsed = [float(h["x-photonmap-elapsed-seconds"]) for h, _ in got]
    assert elapsed == sorted(elapsed), elapsed
    # The first refinement is one ordinary frame: it comes well inside a minute.
    assert first_s < 60, first_s
    m = srv.metrics()
    assert m["photonmap_progressive_streams_total"] == 1
    assert m["photonmap_progressive_passes_total"] >= 6


@pytest.mark.time_limit(180)
def test_closing_the_stream_frees_the_worker(one_worker):
    srv, sid = one_worker
    # Passes of this frame take a while; the budget is far longer than the test.
    r = stream(srv, sid, width=96, height=96, spp=8, time_budget=120)
    first = next(parts(r))
    assert first[0]["x-photonmap-pass"] == "1"
    r.close()
    # The server notices within one pass (it polls the socket between parts
    # and cancels the pass running): the stream counts as abandoned and no
    # render is left running.
    deadline = time.monotonic() + 60
    while True:
        m = srv.metrics()
        if m.get("photonmap_progressive_abandoned_total", 0) >= 1 and m["photonmap_renders_running"] == 0:
            break
        assert time.monotonic() < deadline, m
        time.sleep(0.1)
    passes = m["photonmap_progressive_passes_total"]
    # The one worker serves a plain frame at once, and the passes have stopped.
    t0 = time.monotonic()
    f = srv.get(f"/v1/scenes/{sid}/frame", params=SMALL_FRAME, timeout=60)
    assert f.status_code == 200, f.text[:300]
    assert time.monotonic() - t0 < 30
    time.sleep(1.0)
    assert srv.metric("photonmap_progressive_passes_total") == passes


@pytest.mark.time_limit(180)
def test_other_frames_interleave_between_passes(one_worker):
    srv, sid = one_worker
    # One worker, a stream of passes for 20 s: a plain frame asked meanwhile
    # takes a turn between two passes instead of waiting for the budget.
    r = stream(srv, sid, time_budget=20)
    it = parts(r)
    next(it)
    f = srv.get(f"/v1/scenes/{sid}/frame", params={**SMALL_FRAME, "seed": 7}, timeout=60)
    assert f.status_code == 200, f.text[:300]
    served = time.monotonic()
    last = None
    for headers, _ in it:
        last = headers
    finished = time.monotonic()
    r.close()
    assert last is not None and last["x-photonmap-stopped-by"] == "time_budget", last
    assert served < finished - 1.0, (served, finished)


@pytest.mark.time_limit(120)
def test_converge_answers_one_frame(one_worker):
    srv, sid = one_worker
    r = srv.get(f"/v1/scenes/{sid}/frame", params={**SMALL_FRAME, "quality": "converge", "max_passes": 3},
                timeout=60)
    assert r.status_code == 200, r.text[:300]
    assert r.headers["Content-Type"] == "image/png"
    assert png_size(r.content) == (SMALL_FRAME["width"], SMALL_FRAME["height"])
    assert r.headers["X-Photonmap-Passes"] == "3"
    assert r.headers["X-Photonmap-Stopped-By"] == "max_passes"
    assert float(r.headers["X-Photonmap-Error"]) > 0
    m = srv.metrics()
    assert m["photonmap_progressive_converged_total"] == 1
    assert m["photonmap_progressive_passes_total"] == 3


@pytest.mark.time_limit(120)
def test_time_budget_is_cut_to_the_servers_limit(start_server, cornell_bytes):
    srv = start_server("--render-threads", "1", "--max-progressive-seconds", "2")
    r = srv.upload(cornell_bytes, SMALL_PHOTONS)
    sid = r.json()["id"]
    srv.wait_ready(sid)
    r = stream(srv, sid, time_budget=1000)
    assert float(r.headers["X-Photonmap-Time-Budget"]) == pytest.approx(2.0)
    got = list(parts(r))
    r.close()
    assert got and got[-1][0]["x-photonmap-stopped-by"] == "time_budget"


@pytest.mark.parametrize("params, parameter", [
    ({"progressive": "2"}, "progressive"),
    ({"progressive": "1", "max_passes": "0"}, "max_passes"),
    ({"max_passes": "3"}, "max_passes"),
    ({"quality": "best"}, "converge"),
])
def test_bad_progressive_parameters(server, cornell_id, params, parameter):
    r = server.get(f"/v1/scenes/{cornell_id}/frame", params={**SMALL_FRAME, **params})
    assert_error(r, 400, "bad_request", mentions=parameter)


def test_path_frames_refuse_progressive(server, cornell_id):
    r = server.post(f"/v1/scenes/{cornell_id}/paths",
                    json={"poses": [{"eye": [0, 1, 3.9], "target": [0, 1, 0]}]})
    assert r.status_code == 201, r.text
    pid = r.json()["id"]
    r = server.get(f"/v1/scenes/{cornell_id}/paths/{pid}/frames/0", params={**SMALL_FRAME, "progressive": 1})
    assert_error(r, 400, "bad_request", mentions="progressive")

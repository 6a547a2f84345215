"""Load control and shutdown: a full render queue answers 429, a render past
the request timeout 503, and SIGTERM during work exits cleanly."""

from __future__ import annotations

import concurrent.futures
import signal
import threading
import time

import requests

from conftest import SMALL_FRAME, SMALL_PHOTONS, assert_error

HEAVY_FRAME = {"width": 128, "height": 128, "spp": 16, "gather_rays": 8}


def ready_scene(srv, cornell_bytes, seed=1) -> str:
    sid = srv.upload(cornell_bytes, {**SMALL_PHOTONS, "seed": seed}).json()["id"]
    srv.wait_ready(sid)
    return sid


def test_full_queue_answers_429_with_retry_after(start_server, cornell_bytes):
    srv = start_server("--render-threads", "1", "--queue-length", "1", "--http-threads", "16")
    sid = ready_scene(srv, cornell_bytes)

    def fetch(i):
        return requests.get(f"{srv.url}/v1/scenes/{sid}/frame", params={**HEAVY_FRAME, "seed": i}, timeout=120)

    with concurrent.futures.ThreadPoolExecutor(6) as pool:
        answers = list(pool.map(fetch, range(6)))
    codes = sorted(a.status_code for a in answers)
    assert 429 in codes and 200 in codes, codes
    assert set(codes) <= {200, 429}, codes
    for a in answers:
        if a.status_code == 429:
            assert_error(a, 429, "queue_full")
            assert int(a.headers["Retry-After"]) >= 1
    assert srv.metric("photonmap_renders_rejected_total") == codes.count(429)
    assert srv.healthy()


def test_render_past_the_request_timeout_is_cancelled(start_server, cornell_bytes):
    # Admission would refuse this frame by its predicted cost (--max-frame-seconds
    # defaults to the timeout): let it in, as a frame the model underestimates.
    srv = start_server("--request-timeout", "1", "--max-frame-seconds", "1000")
    sid = ready_scene(srv, cornell_bytes)
    t0 = time.monotonic()
    r = srv.get(f"/v1/scenes/{sid}/frame", params={"width": 512, "height": 512, "spp": 64})
    assert_error(r, 503, "timeout")
    assert time.monotonic() - t0 < 10
    deadline = time.monotonic() + 30
    while srv.get("/healthz").json()["renders_running"] > 0:  # the cancelled render stops
        assert time.monotonic() < deadline
        time.sleep(0.05)
    assert srv.get(f"/v1/scenes/{sid}/frame", params=SMALL_FRAME).status_code == 200


def test_sigterm_during_a_render_exits_cleanly(start_server, cornell_bytes):
    srv = start_server()
    sid = ready_scene(srv, cornell_bytes)
    result = {}

    def slow():
        try:
            result["r"] = requests.get(f"{srv.url}/v1/scenes/{sid}/frame",
                                       params={"width": 512, "height": 512, "spp": 64}, timeout=120)
        except requests.RequestException as e:
            result["e"] = e

    t = threading.Thread(target=slow)
    t.start()
    deadline = time.monotonic() + 30
    while srv.get("/healthz").json()["renders_running"] < 1:
        assert time.monotonic() < deadline
        time.sleep(0.01)
    t0 = time.monotonic()
    assert srv.stop(signal.SIGTERM, timeout=30) == 0
    assert time.monotonic() - t0 < 15, "shutdown did not cancel the render"
    t.join(30)
    # The request in flight got an answer (503: cancelled) before the server left.
    assert "r" in result, result
    assert_error(result["r"], 503)


def test_sigterm_during_a_build_exits_cleanly(start_server, cornell_bytes):
    srv = start_server()
    sid = srv.upload(cornell_bytes, {"global_photons": 5_000_000, "caustics": "off"}).json()["id"]
    deadline = time.monotonic() + 30
    while srv.scene(sid)["status"] != "building":
        assert time.monotonic() < deadline
        time.sleep(0.01)
    t0 = time.monotonic()
    assert srv.stop(signal.SIGINT, timeout=30) == 0
    assert time.monotonic() - t0 < 15, "shutdown did not cancel the build"

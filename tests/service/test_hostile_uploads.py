"""Uploads under hostile clients: JSON that costs more to parse than it
weighs, small files that instance into huge scenes, identical POSTs racing, a
GLB with a JSON media type, a frame waiting for a scene deleted mid-build, and
frames waiting for builds. Each asserts the answer and the server's peak RSS
against a stated budget."""

from __future__ import annotations

import concurrent.futures
import threading
import time

import requests

from conftest import SMALL_PHOTONS, assert_error
from gltf_inputs import instanced_mesh, to_bytes, to_glb
from hostile import MiB, current_rss, peak_rss

BUDGET = 128 * MiB  # the server's own ~30 MiB plus what one refused upload may cost


def test_deep_json_is_refused_before_parsing(start_server):
    """8 MiB of '[' is refused (422) by the scan before parsing, which would take
    hundreds of MB."""
    srv = start_server()
    r = srv.upload(b"[" * (8 * MiB))
    assert_error(r, 422, "invalid_scene", "nested deeper")
    peak = peak_rss(srv)
    print(f"8 MiB of '[': peak RSS {peak / MiB:.1f} MiB")
    assert peak < BUDGET


def test_many_small_json_values_are_refused_and_memory_released(start_server):
    """16 MiB of balanced '[],' is refused by the value count before parsing (over a
    GB if parsed), and nothing of it stays held afterwards."""
    srv = start_server()
    body = b"[" + b"[]," * (16 * MiB // 3) + b"[]]"
    r = srv.upload(body)
    assert_error(r, 422, "invalid_scene", "--max-json-values")
    peak = peak_rss(srv)
    after = current_rss(srv)
    print(f"16 MiB of '[],': peak RSS {peak / MiB:.1f} MiB, afterwards {after / MiB:.1f} MiB")
    assert peak < BUDGET
    assert after < 64 * MiB


def test_deep_camera_path_is_refused(start_server, cornell_bytes):
    srv = start_server()
    sid = srv.upload(cornell_bytes, SMALL_PHOTONS).json()["id"]
    r = srv.post(f"/v1/scenes/{sid}/paths", data=b"[" * MiB, headers={"Content-Type": "application/json"})
    assert_error(r, 400, "bad_request", "nested deeper")
    assert peak_rss(srv) < BUDGET


def test_instancing_past_the_triangle_cap_is_refused_before_loading(start_server):
    """A 531 KB glTF (a 10k-triangle mesh on 1000 nodes) is refused from its accessor
    counts before loading, which would take seconds and over a GB."""
    srv = start_server()
    body = to_bytes(instanced_mesh(10_000, 1000))
    assert len(body) < 600_000
    t0 = time.monotonic()
    r = srv.upload(body, SMALL_PHOTONS)
    took = time.monotonic() - t0
    err = assert_error(r, 422, "limit_exceeded", "--max-triangles")
    assert "10000000" in err["message"], err
    peak = peak_rss(srv)
    print(f"10k triangles x 1000 nodes: {r.status_code} in {took:.2f} s, peak RSS {peak / MiB:.1f} MiB")
    assert peak < BUDGET
    assert srv.metric("photonmap_scene_loads_total") == 0


def test_identical_posts_racing_load_once(start_server):
    """Eight identical POSTs at once load once (~110 MB), not eight times."""
    srv = start_server()
    body = to_bytes(instanced_mesh(100_000, 8))  # 800k triangles: ~100 MB to load
    params = {"global_photons": 1000, "caustic_photons": 0}

    def post(_):
        return requests.post(srv.url + "/v1/scenes", data=body, params=params,
                             headers={"Content-Type": "model/gltf+json"}, timeout=120)

    with concurrent.futures.ThreadPoolExecutor(8) as pool:
        answers = list(pool.map(post, range(8)))
    codes = sorted(a.status_code for a in answers)
    assert codes.count(202) == 1 and codes.count(200) == 7, codes
    assert len({a.json()["id"] for a in answers}) == 1
    loads = srv.metric("photonmap_scene_loads_total")
    peak = peak_rss(srv)
    print(f"8 identical POSTs of 800k triangles: {loads} load(s), peak RSS {peak / MiB:.1f} MiB")
    assert loads == 1
    assert peak < 384 * MiB


def test_glb_sent_as_json_is_415(start_server, cornell):
    """A GLB sent as application/json or model/gltf+json is 415 naming model/gltf-binary."""
    srv = start_server()
    glb = to_glb(cornell)
    for t in ("application/json", "model/gltf+json"):
        r = srv.upload(glb, SMALL_PHOTONS, content_type=t)
        assert_error(r, 415, "unsupported_media_type", "model/gltf-binary")
    assert srv.upload(glb, SMALL_PHOTONS, content_type="model/gltf-binary").status_code == 202


def slow_build_scene(srv, cornell_bytes, seed=1) -> str:
    r = srv.upload(cornell_bytes, {"global_photons": 3_000_000, "caustic_photons": 0, "seed": seed})
    assert r.status_code == 202, r.text
    return r.json()["id"]


def test_frame_waiting_for_a_scene_deleted_mid_build_is_404(start_server, cornell_bytes):
    """404 for a scene deleted while a frame waits for its build, not a 503 as if the
    server were shutting down."""
    srv = start_server()
    sid = slow_build_scene(srv, cornell_bytes)
    result = {}

    def frame():
        result["r"] = requests.get(f"{srv.url}/v1/scenes/{sid}/frame",
                                   params={"width": 16, "height": 16, "spp": 1, "wait": 30}, timeout=60)

    t = threading.Thread(target=frame)
    t.start()
    time.sleep(0.5)
    assert srv.request("DELETE", f"/v1/scenes/{sid}").status_code == 204
    t.join(60)
    assert_error(result["r"], 404, "not_found", "deleted")


def test_frames_waiting_for_builds_are_capped(start_server, cornell_bytes):
    """Frames waiting for a build hold an HTTP thread each: past --max-waiting-frames
    they are answered 503 + Retry-After at once, and /healthz stays answered."""
    srv = start_server("--max-waiting-frames", "2")
    sid = slow_build_scene(srv, cornell_bytes, seed=2)

    def frame(_):
        t0 = time.monotonic()
        r = requests.get(f"{srv.url}/v1/scenes/{sid}/frame",
                         params={"width": 16, "height": 16, "spp": 1, "wait": 3}, timeout=60)
        return r, time.monotonic() - t0

    with concurrent.futures.ThreadPoolExecutor(6) as pool:
        futures = [pool.submit(frame, i) for i in range(6)]
        time.sleep(0.5)
        assert srv.healthy()
        answers = [f.result() for f in futures]
    quick = [r for r, dt in answers if r.status_code == 503 and dt < 2.5]
    assert len(quick) >= 4, [(r.status_code, round(dt, 2)) for r, dt in answers]
    for r in quick:
        assert_error(r, 503, "not_ready")
        assert int(r.headers["Retry-After"]) >= 1
    srv.request("DELETE", f"/v1/scenes/{sid}")

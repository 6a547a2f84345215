"""The cache under a byte budget, and persistence across restarts."""

from __future__ import annotations

import threading
import time

from conftest import SMALL_FRAME, SMALL_PHOTONS

# A frame slow enough to be in flight while another scene builds.
SLOW_FRAME = {"width": 160, "height": 160, "spp": 36, "gather_rays": 8}


def listed(srv, sid) -> dict:
    """The scene as GET /v1/scenes reports it (the listing does not trigger builds)."""
    return next(s for s in srv.get("/v1/scenes").json()["scenes"] if s["id"] == sid)


def test_budget_for_one_scene_evicts_the_older_one(start_server, cornell_bytes, tmp_path):
    params_a = {**SMALL_PHOTONS, "seed": 1}
    params_b = {**SMALL_PHOTONS, "seed": 2}
    # Measure one scene's real bytes, then restart with room for 1.5 of them.
    data = tmp_path / "evict"
    probe = start_server(data_dir=data)
    a = probe.upload(cornell_bytes, params_a).json()["id"]
    size = probe.wait_ready(a)["bytes"]["total"]
    assert probe.stop() == 0
    srv = start_server("--cache-bytes", str(int(size * 1.5)), data_dir=data)

    first = srv.get(f"/v1/scenes/{a}/frame", params=SMALL_FRAME)
    assert first.status_code == 200 and first.headers["X-Photonmap-Cache"] == "miss"
    assert listed(srv, a)["cached"] is True

    # A slow frame of A is in flight while B is built and evicts A.
    slow = {}
    t = threading.Thread(target=lambda: slow.update(r=srv.get(f"/v1/scenes/{a}/frame", params=SLOW_FRAME)))
    t.start()
    deadline = time.monotonic() + 30
    while srv.metric("photonmap_renders_running") < 1:
        assert time.monotonic() < deadline and t.is_alive(), "the slow frame never started"
        time.sleep(0.01)
    b = srv.upload(cornell_bytes, params_b).json()["id"]
    while srv.metric("photonmap_cache_evictions_total") < 1:
        assert time.monotonic() < deadline, "nothing was evicted"
        time.sleep(0.02)
    in_flight_at_eviction = t.is_alive()
    assert listed(srv, a)["status"] == "stored" and listed(srv, a)["cached"] is False
    assert listed(srv, b)["status"] == "ready" and listed(srv, b)["cached"] is True
    m = srv.metrics()
    assert m["photonmap_cache_bytes"] <= int(size * 1.5)
    t.join(60)
    assert slow["r"].status_code == 200 and slow["r"].content.startswith(b"\x89PNG"), slow["r"].text[:300]
    assert in_flight_at_eviction, "the frame finished before the eviction: make SLOW_FRAME slower"

    # Using A again rebuilds it (and evicts B); builds are deterministic.
    builds = srv.metric("photonmap_builds_started_total")
    again = srv.get(f"/v1/scenes/{a}/frame", params=SMALL_FRAME)
    assert again.status_code == 200 and again.headers["X-Photonmap-Cache"] == "miss"
    assert again.content == first.content
    assert srv.metric("photonmap_builds_started_total") == builds + 1
    assert srv.metric("photonmap_cache_evictions_total") == 2
    assert listed(srv, b)["cached"] is False


def test_restart_keeps_scenes_and_paths(start_server, cornell_bytes, tmp_path):
    data = tmp_path / "persist"
    srv = start_server(data_dir=data)
    sid = srv.upload(cornell_bytes, {**SMALL_PHOTONS, "seed": 5}).json()["id"]
    srv.wait_ready(sid)
    frame = srv.get(f"/v1/scenes/{sid}/frame", params=SMALL_FRAME).content
    pid = srv.post(f"/v1/scenes/{sid}/paths",
                   json={"keyframes": [{"eye": [0, 0, 3.9], "target": [0, 0, 0]},
                                       {"eye": [0.5, 0, 3.9], "target": [0, 0, 0]}], "frames": 8}).json()["id"]
    path_frame = srv.get(f"/v1/scenes/{sid}/paths/{pid}/frames/5", params=SMALL_FRAME).content
    assert srv.stop() == 0

    again = start_server(data_dir=data)
    scenes = again.get("/v1/scenes").json()["scenes"]
    assert [s["id"] for s in scenes] == [sid]
    assert scenes[0]["status"] == "stored" and scenes[0]["cached"] is False
    assert scenes[0]["effects"]["caustics"]["enabled"] is True
    r = again.get(f"/v1/scenes/{sid}/frame", params=SMALL_FRAME)
    assert r.status_code == 200 and r.headers["X-Photonmap-Cache"] == "miss"
    assert r.content == frame, "the rebuilt maps give a different frame"
    assert again.get(f"/v1/scenes/{sid}/paths/{pid}/frames/5", params=SMALL_FRAME).content == path_frame
    assert again.metric("photonmap_builds_started_total") == 1
    # Uploading it again after the restart is still the same scene.
    assert again.upload(cornell_bytes, {**SMALL_PHOTONS, "seed": 5}).status_code == 200
    # Deleted scenes stay deleted.
    assert again.request("DELETE", f"/v1/scenes/{sid}").status_code == 204
    assert again.stop() == 0
    third = start_server(data_dir=data)
    assert third.get("/v1/scenes").json()["scenes"] == []


def test_status_request_rebuilds_a_stored_scene(start_server, cornell_bytes, tmp_path):
    """After a restart GET /v1/scenes/{id} counts as use: a client polling for
    "ready" (the web viewer, the Python client) gets there."""
    data = tmp_path / "poll"
    srv = start_server(data_dir=data)
    sid = srv.upload(cornell_bytes, {**SMALL_PHOTONS, "seed": 6}).json()["id"]
    srv.wait_ready(sid)
    assert srv.stop() == 0
    again = start_server(data_dir=data)
    assert again.wait_ready(sid)["status"] == "ready"
    assert again.get(f"/v1/scenes/{sid}/frame", params=SMALL_FRAME).headers["X-Photonmap-Cache"] == "hit"

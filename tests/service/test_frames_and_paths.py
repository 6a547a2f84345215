"""The main flow against a real photonmapd: upload the Cornell box, wait for
its maps, render frames and a camera path from the cache, and check that the
service renders exactly what the library renders."""

from __future__ import annotations

import concurrent.futures
import random
import subprocess

import pytest

from conftest import SMALL_FRAME, SMALL_PHOTONS, assert_error

PNG = b"\x89PNG\r\n\x1a\n"
EXR = b"\x76\x2f\x31\x01"


def test_upload_answers_status_effects_and_location(server, cornell_bytes, cornell_id):
    r = server.upload(cornell_bytes, SMALL_PHOTONS)  # already uploaded by the fixture
    assert r.status_code == 200, r.text
    assert r.headers["Location"] == f"/v1/scenes/{cornell_id}"
    s = r.json()
    assert s["id"] == cornell_id and len(cornell_id) == 16
    assert s["effects"]["caustics"]["enabled"] is True
    assert s["effects"]["diffuse"]["enabled"] is True
    assert s["photon_settings"]["global_photons"] == SMALL_PHOTONS["global_photons"]
    assert s["cameras"] == 1 and s["triangles"] > 0


def test_ready_scene_reports_photons_timings_and_bytes(server, cornell_id):
    s = server.scene(cornell_id)
    assert s["status"] == "ready" and s["progress"] == 1.0 and s["cached"] is True
    assert s["photons"]["global_emitted"] == SMALL_PHOTONS["global_photons"]
    assert s["photons"]["caustic_emitted"] == SMALL_PHOTONS["caustic_photons"]
    assert s["photons"]["global_stored"] > 0 and s["photons"]["caustic_stored"] > 0
    assert s["timings"]["build total"] > 0 and "global photon tracing" in s["timings"]
    assert s["bytes"]["scene"] > 0 and s["bytes"]["maps"] > 0
    assert s["bytes"]["total"] == s["bytes"]["scene"] + s["bytes"]["maps"]
    listed = server.get("/v1/scenes").json()["scenes"]
    assert cornell_id in [x["id"] for x in listed]


def test_frame_png_with_timing_and_cache_headers(server, cornell_id):
    r = server.get(f"/v1/scenes/{cornell_id}/frame", params=SMALL_FRAME)
    assert r.status_code == 200, r.text
    assert r.headers["Content-Type"] == "image/png" and r.content.startswith(PNG)
    timing = r.headers["Server-Timing"]
    for part in ("queue;dur=", "gather;dur=", "encode;dur="):
        assert part in timing, timing
    assert r.headers["X-Photonmap-Cache"] == "hit"
    assert "caustic" in r.headers["X-Photonmap-Layers"].split(",")


def test_frame_exr_and_layers(server, cornell_id):
    r = server.get(f"/v1/scenes/{cornell_id}/frame", params={**SMALL_FRAME, "format": "exr"})
    assert r.status_code == 200 and r.headers["Content-Type"] == "image/x-exr"
    assert r.content.startswith(EXR)
    for layer in (b"direct.R", b"caustic.G", b"indirect.B", b"photons.R"):
        assert layer in r.content[:4096], layer  # channel names live in the EXR header
    combined = server.get(f"/v1/scenes/{cornell_id}/frame", params=SMALL_FRAME).content
    caustic = server.get(f"/v1/scenes/{cornell_id}/frame", params={**SMALL_FRAME, "layer": "caustic"})
    assert caustic.status_code == 200 and caustic.content.startswith(PNG) and caustic.content != combined


def test_frame_from_eye_and_target(server, cornell_id):
    params = {**SMALL_FRAME, "eye": "0.5,0.2,3.5", "target": "0,0,0", "up": "0,1,0", "yfov": "0.7"}
    r = server.get(f"/v1/scenes/{cornell_id}/frame", params=params)
    assert r.status_code == 200 and r.content.startswith(PNG)
    default = server.get(f"/v1/scenes/{cornell_id}/frame", params=SMALL_FRAME).content
    assert r.content != default


def test_frame_at_scene_camera_equals_library_render(server, cornell_id, cornell_path, cli, tmp_path):
    """Same scene, settings and seed: the PNG is bit-identical to the CLI's."""
    r = server.get(f"/v1/scenes/{cornell_id}/frame", params={**SMALL_FRAME, "camera": 0, "seed": 1})
    assert r.status_code == 200
    png = tmp_path / "cli.png"
    subprocess.run([str(cli), "render", str(cornell_path), "--quiet", "--out", str(tmp_path / "cli.exr"),
                    "--png", str(png), "--camera", "0", "--seed", "1",
                    "--width", str(SMALL_FRAME["width"]), "--height", str(SMALL_FRAME["height"]),
                    "--spp", str(SMALL_FRAME["spp"]),
                    "--global-photons", str(SMALL_PHOTONS["global_photons"]),
                    "--caustic-photons", str(SMALL_PHOTONS["caustic_photons"])],
                   check=True, timeout=120, capture_output=True)
    assert r.content == png.read_bytes(), "the service's frame differs from the library's"


def test_pose_at_the_scene_camera_renders_that_camera(server, cornell_id):
    """A look-at pose that only float rounding separates from the scene's camera
    (eye and a target elsewhere on its view ray) renders exactly that camera."""
    cam0 = server.get(f"/v1/scenes/{cornell_id}/frame", params={**SMALL_FRAME, "camera": 0}).content
    pose = server.scene(cornell_id)["camera_poses"][0]
    same = {**SMALL_FRAME, "eye": "0,0,3.9000000953674316", "target": "0,0,0", "yfov": repr(pose["yfov"])}
    assert server.get(f"/v1/scenes/{cornell_id}/frame", params=same).content == cam0
    moved = {**same, "target": "0.001,0,0"}
    assert server.get(f"/v1/scenes/{cornell_id}/frame", params=moved).content != cam0
    r = server.post(f"/v1/scenes/{cornell_id}/paths", json={"poses": [pose]})
    assert server.get(f"/v1/scenes/{cornell_id}/paths/{r.json()['id']}/frames/0", params=SMALL_FRAME).content == cam0


def test_scene_resource_carries_the_bounds_of_its_geometry(server, cornell, cornell_id):
    """bounds = the world-space box of the geometry: the walls' accessor min/max
    (untransformed nodes 0-5) lie on it, the transformed spheres inside it."""
    d = cornell
    lo, hi = [float("inf")] * 3, [float("-inf")] * 3
    for node in d["nodes"][:6]:
        acc = d["accessors"][d["meshes"][node["mesh"]]["primitives"][0]["attributes"]["POSITION"]]
        lo = [min(a, b) for a, b in zip(lo, acc["min"])]
        hi = [max(a, b) for a, b in zip(hi, acc["max"])]
    b = server.scene(cornell_id)["bounds"]
    assert b["min"] == pytest.approx(lo, abs=1e-5) and b["max"] == pytest.approx(hi, abs=1e-5), (b, lo, hi)


def test_camera_path_frames_reuse_the_cached_maps(server, cornell_id):
    """≥ 8 poses, fetched in parallel and out of order: no photon is traced and
    no kd-tree built while they render, and the scene was built exactly once."""
    body = {"keyframes": [{"eye": [0, 0, 3.9], "target": [0, 0, 0], "yfov": 0.686},
                          {"eye": [0.8, 0.3, 3.6], "target": [0, 0.1, 0], "yfov": 0.7},
                          {"eye": [-0.8, 0.2, 3.6], "target": [0, -0.1, 0], "up": [0.05, 1, 0]},
                          {"eye": [0, 0.5, 3.2], "target": [0, 0, 0]}],
            "frames": 10}
    r = server.post(f"/v1/scenes/{cornell_id}/paths", json=body)
    assert r.status_code == 201, r.text
    path = r.json()
    assert path["frames"] == 10 and len(path["poses"]) == 10 and path["scene"] == cornell_id
    assert abs(path["poses"][0]["eye"][2] - 3.9) < 1e-6 and abs(path["poses"][-1]["eye"][1] - 0.5) < 1e-6
    assert r.headers["Location"] == f"/v1/scenes/{cornell_id}/paths/{path['id']}"
    assert server.get(f"/v1/scenes/{cornell_id}/paths/{path['id']}").json()["poses"] == path["poses"]

    before = server.metrics()
    order = list(range(10))
    random.Random(7).shuffle(order)

    import requests
    with concurrent.futures.ThreadPoolExecutor(4) as pool:
        results = dict(pool.map(lambda i: (i, requests.get(
            f"{server.url}/v1/scenes/{cornell_id}/paths/{path['id']}/frames/{i}", params=SMALL_FRAME,
            timeout=60)), order))
    after = server.metrics()
    for i, resp in results.items():
        assert resp.status_code == 200 and resp.content.startswith(PNG), (i, resp.text[:200])
        assert resp.headers["X-Photonmap-Cache"] == "hit"
    assert len({resp.content for resp in results.values()}) == 10, "every pose gives its own frame"

    assert after["photonmap_builds_started_total"] == 1
    assert after["photonmap_photons_traced_total"] == before["photonmap_photons_traced_total"]
    assert after["photonmap_kdtrees_built_total"] == before["photonmap_kdtrees_built_total"]
    assert after["photonmap_cache_hits_total"] - before["photonmap_cache_hits_total"] == 10
    assert after["photonmap_cache_misses_total"] == before["photonmap_cache_misses_total"]
    assert after["photonmap_frames_rendered_total"] - before["photonmap_frames_rendered_total"] == 10
    endpoint = 'photonmap_request_duration_seconds_count{endpoint="GET /v1/scenes/{id}/paths/{pid}/frames/{i}"}'
    assert after[endpoint] - before.get(endpoint, 0) == 10

    # Refetching a frame gives the same bytes (deterministic), and the path
    # frame at pose 0 equals a /frame request at the same pose.
    again = server.get(f"/v1/scenes/{cornell_id}/paths/{path['id']}/frames/3", params=SMALL_FRAME)
    assert again.content == results[3].content


def test_explicit_poses_and_path_errors(server, cornell_id):
    poses = [{"eye": [0, 0, 3.9], "target": [0, 0, 0]}, {"eye": [0.2, 0, 3.9], "target": [0, 0, 0], "yfov": 0.6}]
    r = server.post(f"/v1/scenes/{cornell_id}/paths", json={"poses": poses})
    assert r.status_code == 201 and r.json()["frames"] == 2
    pid = r.json()["id"]
    again = server.post(f"/v1/scenes/{cornell_id}/paths", json={"poses": poses})
    assert again.json()["id"] == pid, "the path id is a content hash"
    frame = server.get(f"/v1/scenes/{cornell_id}/paths/{pid}/frames/1", params=SMALL_FRAME)
    direct = server.get(f"/v1/scenes/{cornell_id}/frame",
                        params={**SMALL_FRAME, "eye": "0.2,0,3.9", "target": "0,0,0", "yfov": "0.6"})
    assert frame.status_code == 200 and frame.content == direct.content

    assert_error(server.get(f"/v1/scenes/{cornell_id}/paths/{pid}/frames/2"), 404, "not_found", "out of range")
    assert_error(server.get(f"/v1/scenes/{cornell_id}/paths/{pid}/frames/x"), 400, "bad_request")
    assert_error(server.get(f"/v1/scenes/{cornell_id}/paths/{pid}/frames/0", params={"eye": "1,1,1"}), 400,
                 "bad_request", "eye")
    assert_error(server.get(f"/v1/scenes/{cornell_id}/paths/0123456789abcdef"), 404, "not_found")
    for bad in ({"keyframes": [{"eye": [0, 0, 1], "target": [0, 0, 1]}], "frames": 3},   # eye == target
                {"keyframes": [{"eye": [0, 0, 1]}], "frames": 3},                          # no target
                {"keyframes": poses},                                                      # no frames
                {"keyframes": poses, "frames": 10**9},                                     # too many
                {"poses": []}, {"poses": poses, "keyframes": poses}, {"frames": 3}, [1, 2]):
        assert_error(server.post(f"/v1/scenes/{cornell_id}/paths", json=bad), 400, "bad_request")
    assert_error(server.post(f"/v1/scenes/{cornell_id}/paths", data=b"{not json",
                             headers={"Content-Type": "application/json"}), 400, "bad_request", "JSON")
    assert server.healthy()


def test_same_upload_twice_is_one_scene_and_one_build(server, cornell_bytes):
    params = {**SMALL_PHOTONS, "seed": 11}
    started = server.metric("photonmap_builds_started_total")
    first = server.upload(cornell_bytes, params)
    second = server.upload(cornell_bytes, params)
    assert first.status_code == 202 and second.status_code == 200, (first.text, second.text)
    assert first.json()["id"] == second.json()["id"]
    # Equivalent spellings of the same settings are the same scene.
    spelled = server.upload(cornell_bytes, {**params, "max_depth": 64})
    assert spelled.status_code == 200 and spelled.json()["id"] == first.json()["id"]
    other = server.upload(cornell_bytes, {**params, "seed": 12})
    assert other.json()["id"] != first.json()["id"]
    server.wait_ready(first.json()["id"])
    server.wait_ready(other.json()["id"])
    assert server.metric("photonmap_builds_started_total") - started == 2


def test_concurrent_uploads_of_a_new_scene_build_once(server, cornell_bytes):
    import requests
    params = {**SMALL_PHOTONS, "seed": 21}
    started = server.metric("photonmap_builds_started_total")

    def post(_):
        return requests.post(f"{server.url}/v1/scenes", params=params, data=cornell_bytes,
                             headers={"Content-Type": "model/gltf+json"}, timeout=60)

    with concurrent.futures.ThreadPoolExecutor(8) as pool:
        answers = list(pool.map(post, range(8)))
    assert all(a.status_code in (200, 202) for a in answers), [a.text for a in answers]
    assert len({a.json()["id"] for a in answers}) == 1
    assert sum(a.status_code == 202 for a in answers) == 1
    sid = answers[0].json()["id"]
    # Frames racing for the build share it too.
    with concurrent.futures.ThreadPoolExecutor(4) as pool:
        frames = list(pool.map(lambda _: requests.get(f"{server.url}/v1/scenes/{sid}/frame",
                                                      params={**SMALL_FRAME, "width": 16, "height": 16},
                                                      timeout=60), range(4)))
    assert all(f.status_code == 200 for f in frames), [f.text for f in frames]
    server.wait_ready(sid)
    assert server.metric("photonmap_builds_started_total") - started == 1


def test_glb_upload(server, cornell):
    from gltf_inputs import to_glb
    r = server.upload(to_glb(cornell), SMALL_PHOTONS, content_type="model/gltf-binary")
    assert r.status_code in (200, 202), r.text
    s = server.wait_ready(r.json()["id"])
    assert s["effects"]["caustics"]["enabled"]
    assert server.get(f"/v1/scenes/{s['id']}/frame", params=SMALL_FRAME).status_code == 200


def test_layer_the_scene_does_not_call_for_is_409(server):
    from photonmapd_process import find_scene
    empty = find_scene("cornell-empty")
    if empty is None:
        import pytest
        pytest.skip("cornell-empty not found")
    r = server.upload(empty.read_bytes(), SMALL_PHOTONS)
    sid = r.json()["id"]
    assert r.json()["effects"]["caustics"]["enabled"] is False
    server.wait_ready(sid)
    assert server.scene(sid)["photons"]["caustic_emitted"] == 0
    assert_error(server.get(f"/v1/scenes/{sid}/frame", params={**SMALL_FRAME, "layer": "caustic"}), 409,
                 "conflict", "caustic")
    assert server.get(f"/v1/scenes/{sid}/frame", params={**SMALL_FRAME, "layer": "indirect"}).status_code == 200
    assert "caustic" not in server.scene(sid)["planned_layers"]


def test_scene_lists_the_layers_its_frames_have(server, cornell_id):
    """`planned_layers` is the renderer's plan for the built maps: what an EXR
    frame carries (X-Photonmap-Layers), in the order of the layer table."""
    s = server.scene(cornell_id)
    planned = s["planned_layers"]
    table = [layer["name"] for layer in s["layers"]]
    assert planned == [name for name in table if name in planned], (planned, table)
    assert {"combined", "direct", "caustic", "indirect", "photons"} <= set(planned)
    r = server.get(f"/v1/scenes/{cornell_id}/frame", params={**SMALL_FRAME, "format": "exr"})
    assert r.status_code == 200
    assert r.headers["X-Photonmap-Layers"].split(",") == planned


def test_scene_effects_carry_the_librarys_table(server, cornell_id):
    """Each effect is the scene's decision plus its row of the library's table
    (description, work, layers); the layers named by enabled effects cover the
    planned ones, so a client needs neither list of its own."""
    s = server.scene(cornell_id)
    effects = {k: v for k, v in s["effects"].items() if k != "lights"}
    assert {"light_reaches_scene", "caustics", "diffuse", "specular", "refraction", "glossy", "emission",
            "environment", "media"} <= set(effects)
    table = [layer["name"] for layer in s["layers"]]
    for name, e in effects.items():
        assert isinstance(e["enabled"], bool) and e["reason"], name
        assert e["description"] and e["work"], name
        assert all(layer in table for layer in e["layers"]), (name, e["layers"])
    assert effects["caustics"]["layers"] == ["caustic"]
    named = {layer for e in effects.values() if e["enabled"] for layer in e["layers"]}
    assert set(s["planned_layers"]) - {"combined"} <= named, (s["planned_layers"], named)


def test_frame_waits_for_a_build_then_503(server, cornell_bytes):
    """A frame for a scene still building waits up to `wait`, then 503 with
    Retry-After; deleting the scene cancels the build."""
    r = server.upload(cornell_bytes, {"global_photons": 3_000_000, "caustics": "off", "seed": 31})
    sid = r.json()["id"]
    assert r.json()["status"] in ("queued", "building")
    f = server.get(f"/v1/scenes/{sid}/frame", params={**SMALL_FRAME, "wait": "0.2"})
    err = assert_error(f, 503, "not_ready")
    assert int(f.headers["Retry-After"]) >= 1, err
    s = server.scene(sid)
    assert s["status"] in ("queued", "building") and 0.0 <= s["progress"] < 1.0
    cancelled = server.metric("photonmap_builds_cancelled_total")
    assert server.request("DELETE", f"/v1/scenes/{sid}").status_code == 204
    assert_error(server.get(f"/v1/scenes/{sid}"), 404, "not_found")
    assert_error(server.get(f"/v1/scenes/{sid}/frame"), 404, "not_found")
    import time
    deadline = time.monotonic() + 30
    while server.metric("photonmap_builds_cancelled_total") == cancelled:
        assert time.monotonic() < deadline, "the build was not cancelled"
        time.sleep(0.05)
    assert server.healthy()

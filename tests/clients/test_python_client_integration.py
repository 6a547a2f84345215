"""photonmap_client.Client against a real photonmapd (conftest starts it on a
free 127.0.0.1 port with a temporary data dir; skipped when it is not built)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from conftest import REPO, SMALL_FRAME, SMALL_PHOTONS, make_glb
from photonmap_client import (LAYERS, BadRequest, Conflict, InvalidScene, NotFound, UnsupportedMediaType,
                              orbit_poses)
from photonmap_client.cli import png_size

EXR_MAGIC = b"\x76\x2f\x31\x01"


def empty_box() -> Path:
    for p in (REPO / "scenes" / "cornell-empty" / "cornell-empty.gltf",
              Path("/work/shared/scenes/cornell-empty/cornell-empty.gltf")):
        if p.is_file():
            return p
    pytest.skip("cornell-empty.gltf not found")


def test_health_and_metrics(client):
    assert client.health()["status"] == "ok"
    text = client.metrics_text()
    assert "photonmap_frames_rendered_total" in text
    m = client.metrics()
    assert "photonmap_cache_hits_total" in m and "photonmap_builds_started_total" in m


def test_ready_scene_resource(ready_scene):
    s = ready_scene
    assert s["status"] == "ready" and s["progress"] == 1
    assert len(s["id"]) == 16 and all(c in "0123456789abcdef" for c in s["id"])
    assert s["photon_settings"]["global_photons"] == SMALL_PHOTONS["global_photons"]
    assert s["photon_settings"]["caustic_photons"] == SMALL_PHOTONS["caustic_photons"]
    assert s["effects"]["caustics"]["enabled"] is True
    assert s["triangles"] > 0 and s["cameras"] >= 1
    assert s["photons"]["global_emitted"] > 0


def test_client_layer_names_are_the_servers(ready_scene):
    # The client checks --layer before sending; its tuple is a copy of the
    # library's kLayers table, which the scene resource carries: they must
    # not drift apart.
    assert tuple(layer["name"] for layer in ready_scene["layers"]) == LAYERS


def test_upload_is_idempotent(client, scene_path, ready_scene):
    again = client.upload_scene(scene_path, **SMALL_PHOTONS)
    assert again.id == ready_scene["id"]
    assert again.created is False            # 200, not 202: no second build
    assert again.location == f"/v1/scenes/{again.id}"
    # Other settings: another scene.
    other = client.upload_scene(scene_path, global_photons=20_000, caustic_photons=50_000, seed=2)
    assert other.id != ready_scene["id"]
    client.delete_scene(other.id)
    assert any(s["id"] == ready_scene["id"] for s in client.scenes())


def test_glb_upload(client, scene_path, tmp_path):
    glb = make_glb(scene_path, tmp_path / "cornell-glass.glb")
    up = client.upload_scene(glb, **SMALL_PHOTONS)  # Content-Type from the extension
    s = client.wait_ready(up.id, timeout=90)
    assert s["status"] == "ready" and s["triangles"] > 0
    same = client.upload_scene(glb.read_bytes(), **SMALL_PHOTONS)  # bytes: sniffed as model/gltf-binary
    assert same.id == up.id and not same.created
    client.delete_scene(up.id)


def test_frame_png_with_cache_and_timing(client, ready_scene):
    f = client.frame(ready_scene["id"], **SMALL_FRAME)
    assert f.content_type.startswith("image/png") and png_size(f.data) == (64, 64)
    assert f.cache in ("hit", "miss")
    assert {"queue", "gather", "encode"} <= set(f.server_timing)
    again = client.frame(ready_scene["id"], **SMALL_FRAME)
    assert again.cache == "hit"


def test_frame_from_eye_target_and_layers(client, ready_scene):
    f = client.frame(ready_scene["id"], eye=(0.5, 0.2, 3.5), target=(0, 0, 0), up=(0, 1, 0), yfov=0.7,
                     layer="caustic", **SMALL_FRAME)
    assert png_size(f.data) == (64, 64)
    a = client.frame(ready_scene["id"], camera=0, layer="direct", **SMALL_FRAME)
    b = client.frame(ready_scene["id"], camera=0, layer="indirect", **SMALL_FRAME)
    assert a.data != b.data


def test_frame_exr_and_save(client, ready_scene, tmp_path):
    f = client.frame(ready_scene["id"], format="exr", **SMALL_FRAME)
    assert f.data[:4] == EXR_MAGIC and f.format == "exr"
    out = tmp_path / "f.exr"
    f.save(out)
    assert out.read_bytes() == f.data


def test_path_frames_in_parallel(client, ready_scene):
    sid = ready_scene["id"]
    keyframes = [{"eye": [0, 0, 3.9], "target": [0, 0, 0], "up": [0, 1, 0], "yfov": 0.686},
                 {"eye": [1.0, 0.3, 3.6], "target": [0, 0, 0], "up": [0, 1, 0], "yfov": 0.686},
                 {"eye": [1.8, 0.5, 3.0], "target": [0, 0, 0], "up": [0, 1, 0], "yfov": 0.686}]
    path = client.create_path(sid, keyframes=keyframes, frames=5)
    assert path["scene"] == sid and path["frames"] == 5 and len(path["poses"]) == 5
    assert client.path(sid, path["id"])["frames"] == 5
    seen = []
    frames = client.path_frames(sid, path["id"], max_workers=3, on_frame=lambda i, f: seen.append(i),
                                **SMALL_FRAME)
    assert sorted(seen) == list(range(5))
    assert all(png_size(f.data) == (64, 64) for f in frames)
    assert all(f.cache == "hit" for f in frames)     # the maps are built once per scene
    assert len({f.data for f in frames}) == 5       # the camera moved every frame
    # Explicit poses: frame i equals the single frame at pose i.
    poses = orbit_poses(2, (0, 0, 3.9), (0, 0, 0), yfov=0.686)
    p2 = client.create_path(sid, poses=poses)
    assert p2["frames"] == 2
    one = client.path_frame(sid, p2["id"], 1, **SMALL_FRAME)
    direct = client.frame(sid, eye=poses[1]["eye"], target=poses[1]["target"], up=poses[1]["up"],
                          yfov=poses[1]["yfov"], **SMALL_FRAME)
    assert one.data == direct.data


def test_typed_errors_carry_code_and_message(client, ready_scene, scene_path):
    with pytest.raises(NotFound) as e:
        client.scene("0123456789abcdef")
    assert e.value.status == 404 and e.value.code == "not_found" and e.value.message
    with pytest.raises(BadRequest) as e:  # unknown parameter, named in the message
        client.request("POST", "/v1/scenes", query={"bogus_photons": 1}, body=scene_path.read_bytes(),
                       content_type="model/gltf+json")
    assert "bogus_photons" in e.value.message
    with pytest.raises(UnsupportedMediaType):
        client.upload_scene(scene_path, content_type="text/plain")
    with pytest.raises(BadRequest):
        client.frame(ready_scene["id"], width=-4, height=64)
    with pytest.raises(NotFound):
        client.path_frame(ready_scene["id"], "nopath", 0)


def test_external_uri_is_an_invalid_scene(client):
    doc = {"asset": {"version": "2.0"}, "buffers": [{"uri": "/etc/passwd", "byteLength": 12}]}
    with pytest.raises(InvalidScene) as e:
        client.upload_scene(json.dumps(doc).encode(), content_type="model/gltf+json")
    assert e.value.status == 422


def test_absent_layer_is_a_conflict_and_delete_removes(client):
    up = client.upload_scene(empty_box(), **SMALL_PHOTONS)
    s = client.wait_ready(up.id, timeout=90)
    assert s["effects"]["caustics"]["enabled"] is False
    with pytest.raises(Conflict) as e:
        client.frame(up.id, layer="caustic", **SMALL_FRAME)
    assert e.value.status == 409
    client.delete_scene(up.id)
    with pytest.raises(NotFound):
        client.scene(up.id)
    with pytest.raises(NotFound):
        client.delete_scene(up.id)


def test_names_are_stored_and_listed(client, ready_scene, scene_path):
    # ready_scene was uploaded from its path: named after the file.
    assert ready_scene["name"] == scene_path.name
    up = client.upload_scene(empty_box(), name="my empty box", global_photons=2000, caustic_photons=2000)
    assert up.scene["name"] == "my empty box"
    listed = {s["id"]: s["name"] for s in client.scenes()}
    assert listed[up.id] == "my empty box" and listed[ready_scene["id"]] == scene_path.name
    with pytest.raises(BadRequest, match="name"):
        client.upload_scene(empty_box(), name="bad\nname", global_photons=2001)


def test_multi_file_gltf_is_packed_and_renders(client):
    box = Path("/work/shared/external/gltf-sample-assets/Models/Box/glTF/Box.gltf")
    if not box.is_file():
        pytest.skip(f"{box} not found")
    up = client.upload_scene(box, global_photons=2000, caustic_photons=2000)
    assert up.scene["name"] == "Box.gltf"
    client.wait_ready(up.id, timeout=60)
    f = client.frame(up.id, width=32, height=32, spp=1)
    assert png_size(f.data) == (32, 32)


def test_to_numpy_from_exr_and_png_frames(client, ready_scene):
    np = pytest.importorskip("numpy")
    png = client.frame(ready_scene["id"], **SMALL_FRAME)
    a = png.to_numpy()
    assert a.shape == (64, 64, 3) and a.dtype == np.float32 and 0 <= a.min() and a.max() <= 1
    pytest.importorskip("OpenEXR", reason="PyPI OpenEXR not installed (scripts/python-venv.sh)")
    exr = client.frame(ready_scene["id"], format="exr", aux=True, **SMALL_FRAME)
    b = exr.to_numpy()
    assert b.shape == (64, 64, 3) and b.dtype == np.float32
    # The same render: the PNG is the EXR clipped and quantised to 8-bit sRGB.
    assert np.abs(np.clip(b, 0, 1) - a).max() < 0.02
    assert exr.to_numpy("albedo").shape == (64, 64, 3) and exr.to_numpy("normal").shape == (64, 64, 3)
    assert exr.to_numpy("Z").shape == (64, 64)
    assert exr._repr_png_()[:8] == b"\x89PNG\r\n\x1a\n"


def test_quality_exposure_and_tonemap_reach_the_server(client, ready_scene):
    sid = ready_scene["id"]
    base = client.frame(sid, **SMALL_FRAME)
    bright = client.frame(sid, exposure=4.0, **SMALL_FRAME)
    filmic = client.frame(sid, exposure=4.0, tonemap="aces", **SMALL_FRAME)
    assert len({base.data, bright.data, filmic.data}) == 3
    q = client.frame(sid, quality="preview", width=32, height=32)
    assert png_size(q.data) == (32, 32)


def test_requests_share_one_keep_alive_connection(client, ready_scene):
    client.health()
    sock = client._local.conn.sock
    assert sock is not None
    for _ in range(3):
        client.scene(ready_scene["id"])
    assert client._local.conn.sock is sock

"""Bad requests each get their JSON error with the right status, and the
server keeps answering /healthz after every one of them."""

from __future__ import annotations

import errno
import os
import socket
import time

import pytest

from conftest import SMALL_FRAME, SMALL_PHOTONS, assert_error
from gltf_inputs import to_bytes, to_glb, with_accessor_past_buffer, with_bad_accessor, with_buffer_uri


@pytest.fixture(autouse=True)
def still_healthy(server):
    yield
    assert server.healthy(), "the server stopped answering /healthz"


def test_truncated_glb(server, cornell):
    glb = to_glb(cornell)
    for cut in (10, 30, len(glb) // 2, len(glb) - 7):
        assert_error(server.upload(glb[:cut], SMALL_PHOTONS, "model/gltf-binary"), 422, "invalid_scene")


def test_invalid_json(server):
    assert_error(server.upload(b'{"asset": {"version": "2.0"', SMALL_PHOTONS), 422, "invalid_scene", "JSON")
    assert_error(server.upload(b"\x00\x01garbage", SMALL_PHOTONS, "application/octet-stream"), 422, "invalid_scene")
    assert_error(server.upload(b"[1, 2, 3]", SMALL_PHOTONS), 422, "invalid_scene")
    assert_error(server.upload(b"", SMALL_PHOTONS), 422, "invalid_scene")


def test_bytes_that_are_neither_glb_nor_json_are_named(server):
    """A JPEG (or any other file) posted as a scene is refused naming what it
    is, not as JSON past a nesting limit that invites raising the limit."""
    jpeg = b"\xff\xd8\xff\xe0\x00\x10JFIF\x00" + b"[" * 4096  # brackets in the payload, as a real JPEG has
    for ctype in ("application/octet-stream", "model/gltf-binary", "model/gltf+json"):
        err = assert_error(server.upload(jpeg, SMALL_PHOTONS, ctype), 422, "invalid_scene")
        assert "neither a GLB" in err["message"] and "glTF JSON" in err["message"], err
        assert "FF D8 FF E0" in err["message"] and "0xFF" in err["message"] and "JPEG" in err["message"], err
        assert "--max-json-depth" not in err["message"], err
    err = assert_error(server.upload(b"\x89PNG\r\n\x1a\n" + bytes(64), SMALL_PHOTONS), 422, "invalid_scene")
    assert "PNG image" in err["message"], err
    err = assert_error(server.upload(b"hello, not a scene", SMALL_PHOTONS), 422, "invalid_scene")
    assert "neither a GLB" in err["message"] and "0x68" in err["message"], err
    # JSON that is too deep still says so: that message is right for it.
    assert_error(server.upload(b"[" * 1000, SMALL_PHOTONS), 422, "invalid_scene", "--max-json-depth")


def test_a_multi_file_gltf_is_told_to_pack_into_a_glb(server, cornell):
    """curl or the viewer sending a .gltf whose buffer is a file beside it."""
    err = assert_error(server.upload(to_bytes(with_buffer_uri(cornell, "cornell.bin")), SMALL_PHOTONS), 422,
                       "invalid_scene", "refused")
    assert "photonmap-client upload" in err["message"] and "GLB" in err["message"], err
    # Not for uris no client could pack (a server path, a URL).
    for uri in ("/etc/hostname", "http://127.0.0.1:9/b.bin"):
        err = assert_error(server.upload(to_bytes(with_buffer_uri(cornell, uri)), SMALL_PHOTONS), 422,
                           "invalid_scene", "refused")
        assert "photonmap-client" not in err["message"], err


def test_out_of_range_accessors(server, cornell):
    stored = len(server.get("/v1/scenes").json()["scenes"])
    assert_error(server.upload(to_bytes(with_bad_accessor(cornell)), SMALL_PHOTONS), 422, "invalid_scene", "accessor")
    assert_error(server.upload(to_bytes(with_accessor_past_buffer(cornell)), SMALL_PHOTONS), 422, "invalid_scene")
    assert len(server.get("/v1/scenes").json()["scenes"]) == stored, "a refused upload was stored"


def test_buffer_uri_naming_a_server_file_is_refused_unread(server, cornell, tmp_path):
    for uri in ("/etc/hostname", "file:///etc/hostname", "../../../../etc/hostname", "cornell.bin"):
        err = assert_error(server.upload(to_bytes(with_buffer_uri(cornell, uri)), SMALL_PHOTONS), 422,
                           "invalid_scene")
        assert "refused" in err["message"], err
    # A FIFO proves nobody opened the file: opening its write end without
    # blocking fails with ENXIO as long as no reader has it open.
    fifo = tmp_path / "buffer.bin"
    os.mkfifo(fifo)
    t0 = time.monotonic()
    assert_error(server.upload(to_bytes(with_buffer_uri(cornell, str(fifo))), SMALL_PHOTONS), 422, "invalid_scene")
    assert time.monotonic() - t0 < 10
    with pytest.raises(OSError) as e:
        os.open(fifo, os.O_WRONLY | os.O_NONBLOCK)
    assert e.value.errno == errno.ENXIO, "the server opened the file named by the uri"
    # Also in a GLB, and for image uris.
    glb_doc = dict(cornell)
    glb_doc = {**glb_doc, "images": [{"uri": "/etc/hostname"}]}
    assert_error(server.upload(to_glb(glb_doc), SMALL_PHOTONS, "model/gltf-binary"), 422, "invalid_scene", "images[0]")


def test_buffer_uri_naming_a_remote_address_is_refused_without_connecting(server, cornell):
    listener = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    listener.bind(("127.0.0.1", 0))
    listener.listen(4)
    listener.settimeout(0.5)
    port = listener.getsockname()[1]
    try:
        for uri in (f"http://127.0.0.1:{port}/buffer.bin", f"https://127.0.0.1:{port}/b.bin"):
            err = assert_error(server.upload(to_bytes(with_buffer_uri(cornell, uri)), SMALL_PHOTONS), 422,
                               "invalid_scene")
            assert "refused" in err["message"]
        with pytest.raises(socket.timeout):
            listener.accept()  # nobody connected
    finally:
        listener.close()


def test_oversized_body_is_413(start_server, cornell_bytes):
    srv = start_server("--max-body-bytes", "100000")
    assert len(cornell_bytes) > 100000
    assert_error(srv.upload(cornell_bytes, SMALL_PHOTONS), 413, "payload_too_large")
    assert srv.healthy()
    # Chunked bodies (no Content-Length) are held to the limit too.
    chunks = (cornell_bytes[i:i + 65536] for i in range(0, len(cornell_bytes), 65536))
    r = srv.post("/v1/scenes", data=chunks, headers={"Content-Type": "model/gltf+json"})
    assert_error(r, 413, "payload_too_large")
    assert srv.healthy()


def test_unsupported_media_type_is_415(server, cornell_bytes):
    assert_error(server.upload(cornell_bytes, SMALL_PHOTONS, "text/plain"), 415, "unsupported_media_type")
    assert_error(server.upload(cornell_bytes, SMALL_PHOTONS, "image/png"), 415, "unsupported_media_type")


@pytest.mark.parametrize("params,name", [
    ({"global_photons": 10**12}, "global_photons"),
    ({"caustic_photons": 10**9}, "caustic_photons"),
    ({"global_photons": -5}, "global_photons"),
    ({"max_depth": 0}, "max_depth"),
    ({"global_k": "many"}, "global_k"),
    ({"caustics": "sometimes"}, "caustics"),
    ({"photons": 5}, "photons"),          # unknown parameter
    ({"quality": "ultra"}, "quality"),
])
def test_bad_photon_settings_are_400_naming_them(server, cornell_bytes, params, name):
    assert_error(server.upload(cornell_bytes, {**SMALL_PHOTONS, **params}), 400, "bad_request", name)


@pytest.mark.parametrize("params,name", [
    ({"width": 100000}, "width"),
    ({"width": 16384, "height": 16384}, "width"),   # width x height over --max-pixels
    ({"height": 0}, "height"),
    ({"spp": 100000}, "spp"),
    ({"spp": 5000}, "spp"),                         # over --max-spp
    ({"gather_rays": -1}, "gather_rays"),
    ({"layer": "normals"}, "layer"),
    ({"format": "jpeg"}, "format"),
    ({"camera": 7}, "camera"),
    ({"camera": "x"}, "camera"),
    ({"eye": "1,2"}, "eye"),
    ({"eye": "0,0,1", "target": "0,0,1"}, "eye"),
    ({"eye": "0,0,3"}, "target"),
    ({"eye": "0,0,3", "target": "0,0,0", "yfov": 4}, "yfov"),
    ({"eye": "nan,0,3", "target": "0,0,0"}, "eye"),
    ({"camera": 0, "eye": "0,0,3", "target": "0,0,0"}, "camera"),
    ({"wait": -1}, "wait"),
    ({"zoom": 2}, "zoom"),
])
def test_bad_frame_parameters_are_400_naming_them(server, cornell_id, params, name):
    before = server.metric("photonmap_frames_rendered_total")
    assert_error(server.get(f"/v1/scenes/{cornell_id}/frame", params={**SMALL_FRAME, **params}), 400,
                 "bad_request", name)
    assert server.metric("photonmap_frames_rendered_total") == before


def test_repeated_parameter_is_400(server, cornell_id):
    r = server.get(f"/v1/scenes/{cornell_id}/frame?width=8&width=9")
    assert_error(r, 400, "bad_request", "width")


def test_unknown_ids_are_404(server, cornell_id):
    for path in ("/v1/scenes/0123456789abcdef", "/v1/scenes/0123456789abcdef/frame", "/v1/scenes/..%2f..%2fetc",
                 "/v1/scenes/0123456789abcdef/paths/0123456789abcdef/frames/0", "/v1/nothing", "/nothing"):
        assert_error(server.get(path), 404, "not_found")
    assert_error(server.request("DELETE", "/v1/scenes/0123456789abcdef"), 404, "not_found")
    assert_error(server.post("/v1/scenes/0123456789abcdef/paths", json={"poses": []}), 404, "not_found")


def test_wrong_method_is_405(server, cornell_id):
    for method, path in (("PUT", "/v1/scenes"), ("DELETE", "/v1/scenes"), ("PATCH", f"/v1/scenes/{cornell_id}"),
                         ("POST", "/healthz"), ("DELETE", "/metrics"), ("POST", f"/v1/scenes/{cornell_id}/frame")):
        r = server.request(method, path, data=b"x")
        assert_error(r, 405, "method_not_allowed")
        assert r.headers["Allow"], r.headers


def test_limits_are_configurable_and_named(start_server, cornell_bytes):
    srv = start_server("--max-pixels", "4096", "--max-spp", "8", "--max-photons", "30000")
    assert_error(srv.upload(cornell_bytes, {"global_photons": 40000, "caustic_photons": 1000}), 400,
                 "bad_request", "--max-photons")
    sid = srv.upload(cornell_bytes, {"global_photons": 20000, "caustic_photons": 20000}).json()["id"]
    assert_error(srv.get(f"/v1/scenes/{sid}/frame", params={"width": 128, "height": 64}), 400, "bad_request",
                 "--max-pixels")
    assert_error(srv.get(f"/v1/scenes/{sid}/frame", params={"width": 64, "height": 64, "spp": 9}), 400,
                 "bad_request", "--max-spp")
    assert srv.get(f"/v1/scenes/{sid}/frame", params={"width": 64, "height": 64, "spp": 8}).status_code == 200

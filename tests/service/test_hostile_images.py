"""Images under hostile tenants: a texture decode bomb (a small GLB whose
all-zero 8192x8192 PNG three texture slots share), and image headers that lie
about their size (an EXR environment claiming 16384x16384 in 10 KB, a
run-length HDR that expands to 800 MB, a PNG claiming 8192 rows and holding
4). Each must be refused with a 4xx naming the image before its texels are
allocated, at a peak RSS of at most 256 MiB."""

from __future__ import annotations

import time

import pytest

from conftest import assert_error
from hostile import MiB, peak_rss
from hostile_images import lightless_with_environment, lying_exr, png, rle_hdr, textured_quad

PEAK = 256 * MiB
PHOTONS = {"global_photons": 2000, "caustic_photons": 0}
GLB = "model/gltf-binary"


def refused(srv, body: bytes, status: int, *mentions: str) -> float:
    """Uploads `body`, asserts the refusal and the peak RSS; returns the seconds it took."""
    t0 = time.monotonic()
    r = srv.upload(body, PHOTONS, content_type=GLB)
    took = time.monotonic() - t0
    err = assert_error(r, status)
    for m in mentions:
        assert m in err["message"], err
    peak = peak_rss(srv)
    print(f"{len(body)} bytes: {r.status_code} in {took:.2f} s, peak RSS {peak / MiB:.1f} MiB: {err['message'][:160]}")
    assert peak <= PEAK, f"peak RSS {peak / MiB:.0f} MiB"
    return took


@pytest.mark.time_limit(120)
def test_texture_decode_bomb_is_refused_naming_the_image(start_server):
    """A small GLB with one huge all-zero PNG used by 3 texture slots: 422 naming the image,
    from its header, before decoding."""
    srv = start_server()
    body = textured_quad(png(8192, 8192))
    assert len(body) < 300_000
    took = refused(srv, body, 422, "images[0]", "8192x8192", "--max-texture-bytes")
    assert took < 10
    assert srv.get("/v1/scenes").json() == {"scenes": []}
    assert srv.healthy()


def test_an_image_shared_by_three_textures_is_decoded_once(start_server):
    """An image that three glTF textures name is decoded once (one pyramid per colour space)."""
    srv = start_server()
    # Three slots, three glTF textures, one image: one pyramid of 1024^2 RGBA
    # floats per colour space (sRGB for the base colour, linear for the others).
    body = textured_quad(png(1024, 1024))
    r = srv.upload(body, PHOTONS, content_type=GLB)
    assert r.status_code == 202, r.text
    s = srv.wait_ready(r.json()["id"])
    pyramid = 1024 * 1024 * 16 * 4 // 3
    print(f"scene bytes {s['bytes']['scene'] / MiB:.1f} MiB (one pyramid {pyramid / MiB:.1f} MiB)")
    assert s["bytes"]["scene"] < 2.5 * pyramid, s["bytes"]


def test_texture_budget_is_a_flag(start_server):
    """--max-texture-bytes: past it, the upload is refused naming the image and the flag."""
    srv = start_server("--max-texture-bytes", "8M")
    body = textured_quad(png(1024, 1024), ("baseColorTexture",))
    refused(srv, body, 422, "images[0]", "--max-texture-bytes")
    small = textured_quad(png(256, 256), ("baseColorTexture",))
    assert srv.upload(small, PHOTONS, content_type=GLB).status_code == 202


@pytest.mark.parametrize("budget", [None, "64G"])
def test_exr_environment_with_a_lying_header_is_refused(start_server, budget):
    """A 10 KB EXR whose header claims 16384x16384: 422 before its pixels are allocated."""
    srv = start_server(*(["--max-texture-bytes", budget] if budget else []))
    exr = lying_exr(16384, 16384)
    assert len(exr) < 12_000
    took = refused(srv, lightless_with_environment(exr), 422, "environment", "16384x16384")
    assert took < 10


def test_rle_hdr_environment_past_the_budget_is_refused(start_server):
    """A 4.2 MB run-length HDR (16384x4096) past --max-texture-bytes: 422, nothing kept."""
    srv = start_server()
    hdr = rle_hdr(16384, 4096)
    assert len(hdr) < 4_500_000
    took = refused(srv, lightless_with_environment(hdr), 422, "environment", "16384x4096", "--max-texture-bytes")
    assert took < 10


def test_hdr_claiming_more_rows_than_it_holds_is_refused(start_server):
    """The data check of Radiance HDR: 16384 rows declared, 8 encoded."""
    srv = start_server("--max-texture-bytes", "64G")
    hdr = rle_hdr(16384, 8).replace(b"-Y 8 ", b"-Y 16384 ")
    refused(srv, lightless_with_environment(hdr), 422, "environment", "16384x16384")


@pytest.mark.parametrize("budget", [None, "64G"])
def test_png_claiming_more_rows_than_it_holds_is_refused(start_server, budget):
    """A 1.7 KB PNG claiming 8192x8192 and holding 4 rows: 422 before the image is allocated."""
    srv = start_server(*(["--max-texture-bytes", budget] if budget else []))
    image = png(8192, 8192, rows=4)
    assert len(image) < 2_000
    refused(srv, textured_quad(image, ("baseColorTexture",)), 422, "images[0]")

"""The environment light and the default light through photonmapd:
`environment=R,G,B` and `default_light=false` on POST /v1/scenes are part of
the scene id and change the image; an image environment carried inside the GLB
(scenes[0].extras.photonmap_environment naming a bufferView); the default light
of a light-less upload is reported in the scene JSON."""

from __future__ import annotations

import base64
import copy
import math
import struct

import pytest

from conftest import assert_error
from gltf_inputs import instanced_mesh, to_bytes, to_glb

PHOTONS = {"global_photons": 5000, "caustic_photons": 5000}
FRAME = {"width": 24, "height": 24, "spp": 1, "format": "exr"}


def lightless() -> dict:
    """A strip of quads facing +Z (the default camera looks at it) and no light."""
    d = instanced_mesh(8, 1)
    for key in ("extensionsUsed", "extensions"):
        d.pop(key)
    d["nodes"] = d["nodes"][:1]
    d["scenes"] = [{"nodes": [0]}]
    return d


def rgbe(width: int, height: int, pixel) -> bytes:
    """Flat (uncompressed) Radiance RGBE; pixel(x, y) -> (r, g, b)."""
    out = bytearray(f"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y {height} +X {width}\n".encode())
    for y in range(height):
        for x in range(width):
            r, g, b = pixel(x, y)
            m = max(r, g, b)
            if m < 1e-32:
                out += b"\0\0\0\0"
                continue
            mant, e = math.frexp(m)
            f = mant * 256.0 / m
            out += bytes([int(r * f), int(g * f), int(b * f), e + 128])
    return bytes(out)


def with_embedded_environment(doc: dict, image: bytes, radiance=(1.0, 1.0, 1.0)) -> dict:
    """Appends the image to the buffer, as a bufferView named by the scene's extras."""
    d = copy.deepcopy(doc)
    data = base64.b64decode(d["buffers"][0]["uri"].split(",", 1)[1])
    data += b"\0" * (-len(data) % 4)
    d["bufferViews"].append({"buffer": 0, "byteOffset": len(data), "byteLength": len(image)})
    data += image
    d["buffers"][0] = {"byteLength": len(data),
                       "uri": "data:application/octet-stream;base64," + base64.b64encode(data).decode()}
    d["scenes"][0]["extras"] = {"photonmap_environment": {"bufferView": len(d["bufferViews"]) - 1,
                                                          "radiance": list(radiance)}}
    return d


@pytest.fixture
def env_server(start_server):
    """A server of its own: these uploads must not count in the shared server's build metrics."""
    return start_server()


def frame(server, sid: str) -> bytes:
    server.wait_ready(sid)
    r = server.get(f"/v1/scenes/{sid}/frame", params=FRAME)
    assert r.status_code == 200, r.text
    return r.content


def test_lightless_upload_gets_the_default_light_reported(env_server):
    server = env_server
    r = server.upload(to_bytes(lightless()), PHOTONS)
    assert r.status_code in (200, 202), r.text
    s = r.json()
    assert s["default_light"] is True
    assert [l["type"] for l in s["lights"]] == ["environment"]
    assert s["effects"]["environment"]["enabled"] is True
    assert s["effects"]["lights"]["environment"] is True
    assert any("default light" in w for w in s["warnings"]), s["warnings"]
    assert s["lighting"] == {"default_light": True, "environment": None}

    off = server.upload(to_bytes(lightless()), {**PHOTONS, "default_light": "false"})
    assert off.status_code in (200, 202), off.text
    o = off.json()
    assert o["id"] != s["id"]
    assert o["default_light"] is False and o["lights"] == []
    assert o["lighting"]["default_light"] is False
    assert frame(server, s["id"]) != frame(server, o["id"])


def test_environment_colour_changes_the_id_and_the_image(env_server):
    server = env_server
    body = to_bytes(lightless())
    ids = {}
    for colour in (None, "0.2,0.4,0.8", "1,1,1"):
        params = dict(PHOTONS)
        if colour:
            params["environment"] = colour
        r = server.upload(body, params)
        assert r.status_code in (200, 202), r.text
        ids[colour] = r.json()["id"]
        if colour:
            s = r.json()
            assert s["default_light"] is False
            assert s["lights"][0]["type"] == "environment"
            assert s["lighting"]["environment"] == pytest.approx([float(x) for x in colour.split(",")], rel=1e-6)
    assert len(set(ids.values())) == 3, ids
    # The same parameter again is the same scene (idempotent).
    again = server.upload(body, {**PHOTONS, "environment": "0.2,0.4,0.8"})
    assert again.status_code == 200 and again.json()["id"] == ids["0.2,0.4,0.8"]
    images = {c: frame(server, sid) for c, sid in ids.items()}
    assert images["0.2,0.4,0.8"] != images["1,1,1"]
    assert images["0.2,0.4,0.8"] != images[None]


def test_bad_environment_parameters_are_400(env_server):
    server = env_server
    body = to_bytes(lightless())
    assert_error(server.upload(body, {"environment": "1,2"}), 400, mentions="environment")
    assert_error(server.upload(body, {"environment": "-1,0,0"}), 400, mentions="environment")
    assert_error(server.upload(body, {"default_light": "maybe"}), 400, mentions="default_light")


def test_image_environment_inside_the_glb(env_server):
    server = env_server
    # A sky brighter at the top: one row band of radiance 4 above, 0.25 below.
    image = rgbe(16, 8, lambda x, y: (4.0, 4.0, 4.0) if y < 4 else (0.25, 0.25, 0.25))
    glb = to_glb(with_embedded_environment(lightless(), image, (1.0, 0.5, 0.25)))
    r = server.upload(glb, PHOTONS, content_type="model/gltf-binary")
    assert r.status_code in (200, 202), r.text
    s = r.json()
    assert s["default_light"] is False
    assert [l["type"] for l in s["lights"]] == ["environment"]
    assert "16x8" in s["lights"][0]["name"], s["lights"]
    power = s["lights"][0]["power"]
    assert power[0] > power[1] > power[2] > 0  # the radiance factor (1, 0.5, 0.25)
    # A broken image is a 422 naming the extras entry's image.
    bad = to_glb(with_embedded_environment(lightless(), b"not an image at all"))
    assert_error(server.upload(bad, PHOTONS, content_type="model/gltf-binary"), 422, mentions="environment")

"""Unit tests of what a Python user needs in the first hour: to_numpy() from
PNG and EXR frames, _repr_png_, every server parameter accepted, 503 codes
that must not be retried, multi-file glTF packed into a GLB, one keep-alive
connection per thread."""

from __future__ import annotations

import json
import struct
import threading
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

import pytest

from photonmap_client import Client, Frame, NotReady, OutOfMemory, RenderTimeout, pack_glb
from photonmap_client import png_codec
from photonmap_client.client import frame_params

np = pytest.importorskip("numpy")


def test_png_to_numpy_decodes_srgb_to_linear():
    px = bytes([0, 128, 255] * 6)  # 3x2 RGB
    f = Frame(png_codec.encode(3, 2, 3, px), "image/png", None)
    a = f.to_numpy()
    assert a.shape == (2, 3, 3) and a.dtype == np.float32
    assert a[0, 0, 0] == 0.0 and a[1, 2, 2] == pytest.approx(1.0)
    assert a[0, 1, 1] == pytest.approx(((128 / 255 + 0.055) / 1.055) ** 2.4, rel=1e-5)  # 0.2158
    assert f._repr_png_() == f.data
    with pytest.raises(ValueError, match="format='exr'"):
        f.to_numpy("direct")
    direct = Frame(f.data, "image/png", None, layer="direct")
    assert direct.to_numpy("direct").shape == (2, 3, 3)


def test_exr_to_numpy_keeps_linear_values_and_every_layer(tmp_path):
    OpenEXR = pytest.importorskip("OpenEXR", reason="PyPI OpenEXR not installed (scripts/python-venv.sh)")
    rgb = np.linspace(0, 8, 4 * 5 * 3, dtype=np.float32).reshape(4, 5, 3)  # values above 1 must survive
    z = np.full((4, 5), 2.5, dtype=np.float32)
    channels = {"RGB": rgb, "combined": rgb, "direct": rgb * 0.5, "Z": z}
    path = tmp_path / "t.exr"
    with OpenEXR.File({"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}, channels) as f:
        f.write(str(path))
    frame = Frame(path.read_bytes(), "image/x-exr", None)
    a = frame.to_numpy()
    assert a.shape == (4, 5, 3) and a.dtype == np.float32 and np.array_equal(a, rgb)
    assert np.allclose(frame.to_numpy("direct"), rgb * 0.5)
    assert frame.to_numpy("Z").shape == (4, 5)
    with pytest.raises(KeyError, match="caustic"):
        frame.to_numpy("caustic")
    png = frame._repr_png_()
    w, h, c, _ = png_codec.decode(png)
    assert (w, h, c) == (5, 4, 3)


def test_every_frame_parameter_the_server_accepts():
    q = frame_params(quality="preview", exposure=2.0, tonemap="aces", width=64, wait=3)
    assert q == {"quality": "preview", "exposure": 2.0, "tonemap": "aces", "width": 64, "wait": 3}
    assert frame_params(format="exr", aux=True)["aux"] is True
    assert frame_params(region=(0, 0, 16, 8))["region"] == "0,0,16,8"
    for bad in ({"quality": "ultra"}, {"exposure": 0}, {"tonemap": "sepia"}, {"aux": True},
                {"region": (1, 2)}):
        with pytest.raises(ValueError):
            frame_params(**bad)


class _Handler(BaseHTTPRequestHandler):
    protocol_version = "HTTP/1.1"  # keep-alive
    answers: list = []
    seen: list = []

    def log_message(self, *args):
        pass

    def do_GET(self):
        self.seen.append((self.path, self.client_address[1]))
        status, code = self.answers.pop(0) if self.answers else (200, None)
        body = json.dumps({"error": {"code": code, "message": code}} if code else {"status": "ok"}).encode()
        self.send_response(status)
        self.send_header("Content-Type", "application/json")
        self.send_header("Content-Length", str(len(body)))
        if status == 503:
            self.send_header("Retry-After", "0")
        self.end_headers()
        self.wfile.write(body)


@pytest.fixture
def server():
    handler = type("H", (_Handler,), {"answers": [], "seen": []})
    httpd = ThreadingHTTPServer(("127.0.0.1", 0), handler)
    t = threading.Thread(target=httpd.serve_forever, args=(0.02,), daemon=True)
    t.start()
    yield handler, f"http://127.0.0.1:{httpd.server_address[1]}"
    httpd.shutdown()
    httpd.server_close()


def test_timeout_and_out_of_memory_are_not_retried(server):
    handler, url = server
    c = Client(url, retries=3, max_retry_wait=0.01)
    handler.answers[:] = [(503, "timeout")]
    with pytest.raises(RenderTimeout):
        c.health()
    handler.answers[:] = [(503, "out_of_memory")]
    with pytest.raises(OutOfMemory):
        c.health()
    assert len(handler.seen) == 2  # each asked once
    handler.answers[:] = [(503, "not_ready"), (503, "not_ready")]
    assert c.health() == {"status": "ok"}  # not_ready is retried
    handler.answers[:] = [(503, "not_ready")] * 5
    with pytest.raises(NotReady):
        c.health()


def test_one_keep_alive_connection_per_thread(server):
    handler, url = server
    with Client(url) as c:
        for _ in range(5):
            c.health()
        ports = {port for _, port in handler.seen}
        assert len(handler.seen) == 5 and len(ports) == 1, handler.seen
        t = threading.Thread(target=c.health)
        t.start()
        t.join()
        assert len({port for _, port in handler.seen}) == 2  # another thread, its own connection


def _multi_file_gltf(tmp_path):
    positions = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)
    indices = struct.pack("<3H", 0, 1, 2) + b"\0\0"
    (tmp_path / "geo.bin").write_bytes(positions)
    (tmp_path / "idx data.bin").write_bytes(indices)
    (tmp_path / "tex.png").write_bytes(png_codec.encode(1, 1, 3, b"\x10\x20\x30"))
    doc = {
        "asset": {"version": "2.0"},
        "buffers": [{"uri": "geo.bin", "byteLength": 36}, {"uri": "idx%20data.bin", "byteLength": 8}],
        "bufferViews": [{"buffer": 0, "byteLength": 36}, {"buffer": 1, "byteOffset": 0, "byteLength": 6}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                       "min": [0, 0, 0], "max": [1, 1, 0]},
                      {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}],
        "images": [{"uri": "tex.png"}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}], "scene": 0,
    }
    path = tmp_path / "scene.gltf"
    path.write_text(json.dumps(doc))
    return path, positions, indices


def parse_glb(glb: bytes):
    magic, version, length = struct.unpack("<4sII", glb[:12])
    assert (magic, version, length) == (b"glTF", 2, len(glb))
    n, kind = struct.unpack("<I4s", glb[12:20])
    assert kind == b"JSON" and n % 4 == 0
    doc = json.loads(glb[20:20 + n])
    m, kind2 = struct.unpack("<I4s", glb[20 + n:28 + n])
    assert kind2 == b"BIN\0" and m % 4 == 0
    return doc, glb[28 + n:28 + n + m]


def test_pack_glb_puts_buffers_and_images_in_one_bin_chunk(tmp_path):
    path, positions, indices = _multi_file_gltf(tmp_path)
    doc, bin_chunk = parse_glb(pack_glb(path))
    assert doc["buffers"] == [{"byteLength": len(bin_chunk)}]
    assert all("uri" not in b for b in doc["buffers"]) and "uri" not in doc["images"][0]

    def view(i):
        v = doc["bufferViews"][i]
        assert v["buffer"] == 0 and v["byteOffset"] % 4 == 0
        return bin_chunk[v["byteOffset"]:v["byteOffset"] + v["byteLength"]]
    assert view(0) == positions and view(1) == indices[:6]
    img = doc["images"][0]
    assert img["mimeType"] == "image/png" and view(img["bufferView"])[:8] == b"\x89PNG\r\n\x1a\n"
    (tmp_path / "geo.bin").unlink()
    with pytest.raises(ValueError, match="geo.bin"):
        pack_glb(path)


def test_upload_packs_a_multi_file_gltf(tmp_path):
    path, _, _ = _multi_file_gltf(tmp_path)
    got = {}

    class H(BaseHTTPRequestHandler):
        def log_message(self, *a):
            pass

        def do_POST(self):
            got["path"], got["type"] = self.path, self.headers["Content-Type"]
            got["body"] = self.rfile.read(int(self.headers["Content-Length"]))
            body = b'{"id": "abc"}'
            self.send_response(202)
            self.send_header("Content-Length", str(len(body)))
            self.end_headers()
            self.wfile.write(body)

    httpd = ThreadingHTTPServer(("127.0.0.1", 0), H)
    t = threading.Thread(target=httpd.serve_forever, args=(0.02,), daemon=True)
    t.start()
    try:
        up = Client(f"http://127.0.0.1:{httpd.server_address[1]}").upload_scene(path)
    finally:
        httpd.shutdown()
        httpd.server_close()
    assert up.id == "abc"
    assert got["type"] == "model/gltf-binary" and got["body"][:4] == b"glTF"
    assert got["path"].endswith("name=scene.gltf")

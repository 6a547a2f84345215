"""Unit tests of photonmap_client.client and .errors: header/metrics parsing,
query building, error mapping, and the transport against a small in-process
stand-in server (retry on Retry-After, bounded parallel path frames)."""

import io
import json
import threading
import time
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

import pytest

from photonmap_client import (ApiError, BadRequest, BuildFailed, BuildTimeout, Client, Conflict,
                              InternalError, InvalidScene, NotFound, NotReady, QueueFull,
                              ServerUnreachable, UnsupportedMediaType)
from photonmap_client.client import (build_query, frame_params, parse_metrics, parse_server_timing,
                                     scene_content_type)
from photonmap_client.errors import error_from_response, parse_retry_after
from photonmap_client.progress import ProgressBar


def test_parse_server_timing():
    assert parse_server_timing("queue;dur=0.25, gather;dur=12, encode;desc=\"png\";dur=1.5") == {
        "queue": 0.25, "gather": 12.0, "encode": 1.5}
    assert parse_server_timing(None) == {}
    assert parse_server_timing("cache, x;dur=oops") == {}


def test_parse_metrics():
    text = """# HELP photonmap_cache_hits_total Cache hits.
# TYPE photonmap_cache_hits_total counter
photonmap_cache_hits_total 3
photonmap_cache_bytes 1.5e6
photonmap_request_duration_seconds_bucket{endpoint="frame",le="0.1"} 2
photonmap_request_duration_seconds_bucket{endpoint="a b",le="+Inf"} 4 1700000000
"""
    m = parse_metrics(text)
    assert m["photonmap_cache_hits_total"] == 3
    assert m["photonmap_cache_bytes"] == 1.5e6
    assert m['photonmap_request_duration_seconds_bucket{endpoint="frame",le="0.1"}'] == 2
    assert m['photonmap_request_duration_seconds_bucket{endpoint="a b",le="+Inf"}'] == 4


def test_build_query_keeps_commas_and_drops_none():
    assert build_query({"eye": (0, 0.5, -3.9), "target": [0, 0, 0], "width": 64, "up": None}) == \
        "eye=0,0.5,-3.9&target=0,0,0&width=64"
    assert build_query({"caustics": "off", "name": "a b&c"}) == "caustics=off&name=a+b%26c"


def test_frame_params_checks():
    assert frame_params(camera=0, width=64, layer="direct") == {"camera": 0, "width": 64, "layer": "direct"}
    with pytest.raises(ValueError, match="not both"):
        frame_params(camera=0, eye=(0, 0, 1), target=(0, 0, 0))
    with pytest.raises(ValueError, match="go together"):
        frame_params(eye=(0, 0, 1))
    with pytest.raises(ValueError, match="unknown layer"):
        frame_params(layer="albedo")
    with pytest.raises(ValueError, match="unknown render setting"):
        frame_params(samples=4)
    with pytest.raises(ValueError, match="png or exr"):
        frame_params(format="jpg")


def test_scene_content_type():
    assert scene_content_type("a.GLB", b"") == "model/gltf-binary"
    assert scene_content_type("a.gltf", b"glTF") == "model/gltf+json"
    assert scene_content_type(None, b"glTF\x02\x00\x00\x00") == "model/gltf-binary"
    assert scene_content_type(None, b'{"asset":{}}') == "model/gltf+json"


@pytest.mark.parametrize("status, code, cls", [
    (400, "bad_request", BadRequest), (404, "not_found", NotFound), (409, "conflict", Conflict),
    (415, "unsupported_media_type", UnsupportedMediaType), (422, "invalid_scene", InvalidScene),
    (429, "queue_full", QueueFull), (503, "not_ready", NotReady), (500, "internal", InternalError),
])
def test_error_from_json_body(status, code, cls):
    body = json.dumps({"error": {"code": code, "message": "where it went wrong"}}).encode()
    e = error_from_response(status, body, method="GET", url="http://x/y", retry_after="2")
    assert type(e) is cls and isinstance(e, ApiError)
    assert (e.status, e.code, e.message, e.retry_after) == (status, code, "where it went wrong", 2.0)
    assert code in str(e) and "GET http://x/y" in str(e)


def test_error_without_json_body_falls_back_on_status():
    e = error_from_response(404, b"<html>nope</html>")
    assert type(e) is NotFound and e.code == "not_found" and "nope" in e.message
    e = error_from_response(418, b"")
    assert type(e) is ApiError and e.code == "http_418"
    # An unknown code still keeps the server's words, typed by status.
    e = error_from_response(409, b'{"error": {"code": "layer_absent", "message": "m"}}')
    assert type(e) is Conflict and e.code == "layer_absent"


def test_parse_retry_after():
    assert parse_retry_after("3") == 3.0
    assert parse_retry_after(None) is None
    assert parse_retry_after("Wed, 21 Oct 2015 07:28:00 GMT") is None


def test_progress_bar_on_a_pipe_prints_a_line_per_step():
    out = io.StringIO()
    bar = ProgressBar(out, width=10)
    for f in (0.0, 0.01, 0.02, 0.5, 0.51, 1.0):
        bar.update(f, "global photons")
    bar.update(1.0, "ready")
    bar.finish("done")
    lines = out.getvalue().splitlines()
    assert lines[0] == "[..........]   0%  global photons"
    assert "[#####.....]  50%  global photons" in lines
    assert lines[-2] == "[##########] 100%  ready" and lines[-1] == "done"
    assert len(lines) == 5


def test_progress_bar_on_a_terminal_redraws_in_place():
    class Tty(io.StringIO):
        def isatty(self):
            return True
    out = Tty()
    bar = ProgressBar(out, width=4)
    bar.update(0.5, "building")
    bar.update(1.0, "ready")
    bar.finish()
    assert out.getvalue() == "\r[##..]  50%  building\r[####] 100%  ready   \n"


# -- transport against a stand-in server --------------------------------------------------
class FakeState:
    def __init__(self):
        self.lock = threading.Lock()
        self.requests = []
        self.busy_left = 0       # answer this many frame requests 429 first
        self.in_flight = 0
        self.max_in_flight = 0
        self.polls = 0
        self.build_outcome = "ready"


class FakeHandler(BaseHTTPRequestHandler):
    state: FakeState

    def log_message(self, *args):
        pass

    def _send(self, status, body=b"", ctype="application/json", headers=None):
        self.send_response(status)
        self.send_header("Content-Type", ctype)
        self.send_header("Content-Length", str(len(body)))
        for k, v in (headers or {}).items():
            self.send_header(k, v)
        self.end_headers()
        self.wfile.write(body)

    def _error(self, status, code, message, headers=None):
        self._send(status, json.dumps({"error": {"code": code, "message": message}}).encode(), headers=headers)

    def do_POST(self):
        body = self.rfile.read(int(self.headers.get("Content-Length", 0)))
        self.state.requests.append(("POST", self.path, self.headers.get("Content-Type"), body))
        if self.path.startswith("/v1/scenes?") or self.path == "/v1/scenes":
            self._send(202, json.dumps({"id": "s1", "status": "queued", "progress": 0}).encode(),
                       headers={"Location": "/v1/scenes/s1"})
        elif self.path == "/v1/scenes/s1/paths":
            doc = json.loads(body)
            n = doc.get("frames") or len(doc["poses"])
            self._send(201, json.dumps({"id": "p1", "scene": "s1", "frames": n, "poses": []}).encode())
        else:
            self._error(404, "not_found", f"no route {self.path}")

    def do_GET(self):
        self.state.requests.append(("GET", self.path, None, b""))
        if self.path == "/v1/scenes/s1":
            with self.state.lock:
                self.state.polls += 1
                polls = self.state.polls
            if polls < 3:
                doc = {"id": "s1", "status": "building", "progress": polls / 3, "phase": "global photons"}
            elif self.state.build_outcome == "ready":
                doc = {"id": "s1", "status": "ready", "progress": 1.0}
            elif self.state.build_outcome == "failed":
                doc = {"id": "s1", "status": "failed", "error": {"code": "invalid_scene", "message": "no lights"}}
            else:
                doc = {"id": "s1", "status": "building", "progress": 0.5}
            self._send(200, json.dumps(doc).encode())
        elif self.path.startswith("/v1/scenes/s1/paths/p1/frames/"):
            with self.state.lock:
                if self.state.busy_left > 0:
                    self.state.busy_left -= 1
                    busy = True
                else:
                    busy = False
                    self.state.in_flight += 1
                    self.state.max_in_flight = max(self.state.max_in_flight, self.state.in_flight)
            if busy:
                return self._error(429, "queue_full", "render queue full", headers={"Retry-After": "0"})
            time.sleep(0.05)
            i = self.path.split("/frames/")[1].split("?")[0]
            with self.state.lock:
                self.state.in_flight -= 1
            if i == "13":
                return self._error(400, "bad_request", "frame 13 is unlucky")
            self._send(200, f"frame {i}".encode(), "image/png",
                       {"X-Photonmap-Cache": "hit", "Server-Timing": "queue;dur=0.1, gather;dur=5"})
        elif self.path == "/v1/scenes/s1/paths/p1":
            self._send(200, json.dumps({"id": "p1", "scene": "s1", "frames": 6}).encode())
        elif self.path == "/healthz":
            self._send(200, b'{"status": "ok"}')
        else:
            self._error(404, "not_found", f"no scene at {self.path}")

    def do_DELETE(self):
        self._send(204)


@pytest.fixture
def fake():
    state = FakeState()
    handler = type("H", (FakeHandler,), {"state": state})
    httpd = ThreadingHTTPServer(("127.0.0.1", 0), handler)
    t = threading.Thread(target=httpd.serve_forever, args=(0.02,), daemon=True)
    t.start()
    yield state, Client(f"http://127.0.0.1:{httpd.server_address[1]}", timeout=5)
    httpd.shutdown()
    httpd.server_close()


def test_upload_sends_bytes_type_and_settings(fake, tmp_path):
    state, c = fake
    f = tmp_path / "box.glb"
    f.write_bytes(b"glTF\x02\x00\x00\x00rest")
    up = c.upload_scene(f, global_photons=20000, caustics="off")
    assert up.id == "s1" and up.created and up.location == "/v1/scenes/s1"
    method, path, ctype, body = state.requests[-1]
    assert (method, path, ctype, body) == ("POST", "/v1/scenes?global_photons=20000&caustics=off&name=box.glb",
                                           "model/gltf-binary", b"glTF\x02\x00\x00\x00rest")
    with pytest.raises(ValueError, match="unknown photon setting"):
        c.upload_scene(b"{}", photons=3)


def test_upload_sends_the_light_parameters_the_server_takes(fake):
    state, c = fake
    c.upload_scene(b"{}", name="a", environment=(0.25, 0.5, 1), default_light=False)
    assert state.requests[-1][1] == "/v1/scenes?environment=0.25,0.5,1&default_light=false&name=a"
    c.upload_scene(b"{}", name="b", environment=2, default_light=True)
    assert state.requests[-1][1] == "/v1/scenes?environment=2,2,2&default_light=true&name=b"
    c.upload_scene(b"{}", name="c")
    assert state.requests[-1][1] == "/v1/scenes?name=c"
    for bad in ((1, 2), (-1, 0, 0), (float("nan"),) * 3, "white"):
        with pytest.raises(ValueError, match="environment"):
            c.upload_scene(b"{}", environment=bad)
    with pytest.raises(ValueError, match="default_light"):
        c.upload_scene(b"{}", default_light="false")


def test_typed_error_carries_code_and_message(fake):
    _, c = fake
    with pytest.raises(NotFound) as e:
        c.scene("nope")
    assert e.value.code == "not_found" and "no scene at /v1/scenes/nope" in e.value.message
    assert e.value.status == 404


def test_wait_ready_reports_progress(fake):
    _, c = fake
    seen = []
    s = c.wait_ready("s1", poll_interval=0.01, on_progress=lambda s: seen.append(s["status"]))
    assert s["status"] == "ready" and seen == ["building", "building", "ready"]


def test_wait_ready_raises_build_failed(fake):
    state, c = fake
    state.build_outcome = "failed"
    with pytest.raises(BuildFailed) as e:
        c.wait_ready("s1", poll_interval=0.01)
    assert e.value.code == "invalid_scene" and e.value.message == "no lights"


def test_wait_ready_times_out(fake):
    state, c = fake
    state.build_outcome = "stuck"
    with pytest.raises(BuildTimeout):
        c.wait_ready("s1", timeout=0.2, poll_interval=0.01)


def test_path_frames_are_parallel_bounded_ordered_and_retried(fake):
    state, c = fake
    state.busy_left = 2  # two 429s with Retry-After: 0, retried transparently
    path = c.create_path("s1", keyframes=[{"eye": [0, 0, 3], "target": [0, 0, 0]}], frames=6)
    assert path["frames"] == 6
    arrived = []
    frames = c.path_frames("s1", "p1", max_workers=3, on_frame=lambda i, f: arrived.append(i), width=64)
    assert [f.data for f in frames] == [f"frame {i}".encode() for i in range(6)]
    assert sorted(arrived) == list(range(6))
    assert 1 < state.max_in_flight <= 3
    f = frames[0]
    assert f.cache == "hit" and f.server_timing == {"queue": 0.1, "gather": 5.0} and f.format == "png"
    assert any("frames/0?width=64" in r[1] for r in state.requests)


def test_path_frames_raise_the_first_error(fake):
    _, c = fake
    with pytest.raises(BadRequest, match="unlucky"):
        c.path_frames("s1", "p1", indices=range(10, 16), max_workers=2)


def test_retries_give_up_with_the_typed_error(fake):
    state, c = fake
    state.busy_left = 10
    c.retries = 1
    with pytest.raises(QueueFull) as e:
        c.path_frame("s1", "p1", 0)
    assert e.value.retry_after == 0.0


def test_path_frame_refuses_a_camera(fake):
    _, c = fake
    with pytest.raises(ValueError):
        c.path_frame("s1", "p1", 0, eye=(0, 0, 1), target=(0, 0, 0))


def test_unreachable_server():
    import socket
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    with pytest.raises(ServerUnreachable):
        Client(f"http://127.0.0.1:{port}", timeout=2).health()


def test_delete_and_health(fake):
    _, c = fake
    c.delete_scene("s1")
    assert c.health() == {"status": "ok"}

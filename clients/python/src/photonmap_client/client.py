"""HTTP client for photonmapd (the v1 contract in docs/api.md), on urllib only."""

from __future__ import annotations

import json
import os
import socket
import time
import urllib.error
import urllib.parse
import urllib.request
from collections.abc import Callable, Iterable, Mapping, Sequence
from concurrent.futures import FIRST_EXCEPTION, ThreadPoolExecutor, wait
from dataclasses import dataclass, field

from . import __version__
from .camera_path import format_vec3
from .errors import (ApiError, BuildFailed, BuildTimeout, NotReady, QueueFull,
                     ServerUnreachable, error_from_response)

DEFAULT_SERVER = "http://127.0.0.1:8080"

#: PhotonSettings field names accepted as upload query parameters.
PHOTON_SETTINGS = ("global_photons", "caustic_photons", "max_depth", "global_k", "global_radius",
                   "irradiance_stride", "seed", "caustics", "global_map", "quality")
#: RenderSettings field names accepted by the frame routes.
RENDER_SETTINGS = ("width", "height", "spp", "gather_rays", "area_samples", "caustic_k",
                   "caustic_radius", "glossy_samples", "max_specular_depth", "seed")
LAYERS = ("combined", "direct", "specular", "caustic", "indirect", "emitted", "photons")


@dataclass
class Response:
    status: int
    headers: dict[str, str]  # lower-case names
    body: bytes

    def json(self):
        return json.loads(self.body.decode("utf-8"))


@dataclass
class Upload:
    """What ``POST /v1/scenes`` answered."""
    scene: dict
    created: bool          # 202: a new scene (build started); 200: it already existed
    location: str | None

    @property
    def id(self) -> str:
        return self.scene["id"]


@dataclass
class Frame:
    """One rendered image and what the server said it cost."""
    data: bytes
    content_type: str
    cache: str | None                       # "hit" | "miss" (X-Photonmap-Cache)
    server_timing: dict[str, float] = field(default_factory=dict)  # metric -> ms
    headers: dict[str, str] = field(default_factory=dict)

    @property
    def format(self) -> str:
        return "exr" if "exr" in self.content_type else "png"

    def save(self, path: str | os.PathLike) -> None:
        with open(path, "wb") as f:
            f.write(self.data)


def parse_server_timing(value: str | None) -> dict[str, float]:
    """``"queue;dur=0.1, gather;dur=12"`` -> ``{"queue": 0.1, "gather": 12.0}`` (ms)."""
    out: dict[str, float] = {}
    if not value:
        return out
    for entry in value.split(","):
        parts = [p.strip() for p in entry.split(";")]
        name = parts[0]
        if not name:
            continue
        for p in parts[1:]:
            key, _, val = p.partition("=")
            if key.strip() == "dur":
                try:
                    out[name] = float(val.strip().strip('"'))
                except ValueError:
                    pass
    return out


def parse_metrics(text: str) -> dict[str, float]:
    """Prometheus text -> ``{"name{labels}": value}``; comments skipped."""
    out: dict[str, float] = {}
    for line in text.splitlines():
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        # The sample name may carry {labels} with spaces inside quotes.
        if "{" in line:
            close = line.rindex("}")
            name, rest = line[:close + 1], line[close + 1:]
        else:
            name, _, rest = line.partition(" ")
        fields = rest.split()
        if not fields:
            continue
        try:
            out[name] = float(fields[0])
        except ValueError:
            continue
    return out


def scene_content_type(name: str | None, data: bytes) -> str:
    """The upload Content-Type: from the file extension, else the GLB magic."""
    ext = os.path.splitext(name or "")[1].lower()
    if ext == ".glb":
        return "model/gltf-binary"
    if ext == ".gltf":
        return "model/gltf+json"
    return "model/gltf-binary" if data[:4] == b"glTF" else "model/gltf+json"


def _query_value(value) -> str:
    if isinstance(value, bool):
        return "on" if value else "off"
    if isinstance(value, (list, tuple)):
        return format_vec3(value)
    return str(value)


def build_query(params: Mapping[str, object]) -> str:
    """URL query from params, dropping None; vectors as ``x,y,z`` with bare commas."""
    items = [(k, _query_value(v)) for k, v in params.items() if v is not None]
    return urllib.parse.urlencode(items, safe=",")


def frame_params(*, camera: int | None = None, eye: Sequence[float] | None = None,
                 target: Sequence[float] | None = None, up: Sequence[float] | None = None,
                 yfov: float | None = None, layer: str | None = None, format: str | None = None,
                 wait: float | None = None, **render_settings) -> dict[str, object]:
    """Query parameters of the frame routes; checks what the client can check."""
    if camera is not None and (eye is not None or target is not None):
        raise ValueError("give either camera=N or eye/target, not both")
    if (eye is None) != (target is None):
        raise ValueError("eye and target go together")
    if eye is None and (up is not None or yfov is not None):
        raise ValueError("up and yfov need eye and target")
    if layer is not None and layer not in LAYERS:
        raise ValueError(f"unknown layer {layer!r}; one of {', '.join(LAYERS)}")
    if format is not None and format not in ("png", "exr"):
        raise ValueError(f"format must be png or exr, got {format!r}")
    unknown = set(render_settings) - set(RENDER_SETTINGS)
    if unknown:
        raise ValueError(f"unknown render setting(s): {', '.join(sorted(unknown))}")
    params: dict[str, object] = {"camera": camera, "eye": eye, "target": target, "up": up,
                                 "yfov": yfov}
    params.update(render_settings)
    params.update({"layer": layer, "format": format, "wait": wait})
    return {k: v for k, v in params.items() if v is not None}


class Client:
    """A photonmapd client. Thread-safe: each request opens its own connection.

    ``retries``: how many times a request answered 429 (queue_full) or 503
    (not_ready) is retried after the server's ``Retry-After`` (capped by
    ``max_retry_wait`` seconds) before the typed error is raised.
    """

    def __init__(self, server: str = DEFAULT_SERVER, *, timeout: float = 120.0, retries: int = 3,
                 max_retry_wait: float = 5.0):
        self.server = server.rstrip("/")
        self.timeout = timeout
        self.retries = retries
        self.max_retry_wait = max_retry_wait

    # -- transport -----------------------------------------------------------------
    def request(self, method: str, path: str, *, query: Mapping[str, object] | None = None,
                body: bytes | None = None, content_type: str | None = None,
                retry: bool = True) -> Response:
        """One request; non-2xx answers raise the typed ApiError."""
        url = self.server + path
        q = build_query(query or {})
        if q:
            url += "?" + q
        attempt = 0
        while True:
            try:
                return self._send(method, url, body, content_type)
            except (QueueFull, NotReady) as e:
                if not retry or attempt >= self.retries:
                    raise
                attempt += 1
                delay = e.retry_after if e.retry_after is not None else 0.5 * attempt
                time.sleep(min(max(delay, 0.05), self.max_retry_wait))

    def _send(self, method: str, url: str, body: bytes | None, content_type: str | None) -> Response:
        headers = {"User-Agent": f"photonmap_client/{__version__}", "Accept": "*/*"}
        if content_type:
            headers["Content-Type"] = content_type
        req = urllib.request.Request(url, data=body, method=method, headers=headers)
        try:
            with urllib.request.urlopen(req, timeout=self.timeout) as r:
                return Response(r.status, {k.lower(): v for k, v in r.headers.items()}, r.read())
        except urllib.error.HTTPError as e:
            data = e.read() if e.fp is not None else b""
            raise error_from_response(e.code, data, method=method, url=url,
                                      retry_after=e.headers.get("Retry-After") if e.headers else None) from None
        except urllib.error.URLError as e:
            raise ServerUnreachable(f"{method} {url}: {e.reason}") from None
        except (socket.timeout, TimeoutError, ConnectionError) as e:
            raise ServerUnreachable(f"{method} {url}: {e}") from None

    # -- operations ------------------------------------------------------------------
    def health(self) -> dict:
        return self.request("GET", "/healthz").json()

    def metrics(self) -> dict[str, float]:
        """``GET /metrics`` parsed; ``metrics_text`` gives the raw exposition."""
        return parse_metrics(self.metrics_text())

    def metrics_text(self) -> str:
        return self.request("GET", "/metrics").body.decode("utf-8")

    # -- scenes ----------------------------------------------------------------------
    def upload_scene(self, scene: str | os.PathLike | bytes, *, content_type: str | None = None,
                     **photon_settings) -> Upload:
        """Posts a GLB / self-contained glTF (a file name or its bytes).

        ``photon_settings`` are PhotonSettings fields (``global_photons=20000``,
        ``caustics="off"``, ...); ``None`` values are left to the server.
        """
        unknown = set(photon_settings) - set(PHOTON_SETTINGS)
        if unknown:
            raise ValueError(f"unknown photon setting(s): {', '.join(sorted(unknown))}")
        if isinstance(scene, (bytes, bytearray, memoryview)):
            data, name = bytes(scene), None
        else:
            name = os.fspath(scene)
            with open(name, "rb") as f:
                data = f.read()
        ctype = content_type or scene_content_type(name, data)
        r = self.request("POST", "/v1/scenes", query=photon_settings, body=data, content_type=ctype)
        return Upload(r.json(), r.status == 202, r.headers.get("location"))

    def scenes(self) -> list[dict]:
        return self.request("GET", "/v1/scenes").json()["scenes"]

    def scene(self, scene_id: str) -> dict:
        return self.request("GET", f"/v1/scenes/{_seg(scene_id)}").json()

    def delete_scene(self, scene_id: str) -> None:
        self.request("DELETE", f"/v1/scenes/{_seg(scene_id)}")

    def wait_ready(self, scene_id: str, *, timeout: float | None = 600.0, poll_interval: float = 0.2,
                   on_progress: Callable[[dict], None] | None = None) -> dict:
        """Polls the scene until ``ready``; BuildFailed / BuildTimeout otherwise.

        ``on_progress`` gets every scene resource seen (status, progress, phase).
        """
        deadline = None if timeout is None else time.monotonic() + timeout
        while True:
            s = self.scene(scene_id)
            if on_progress:
                on_progress(s)
            status = s.get("status")
            if status == "ready":
                return s
            if status == "failed":
                err = s.get("error") or {}
                raise BuildFailed(scene_id, err.get("code", "unknown"), err.get("message", ""))
            if deadline is not None and time.monotonic() >= deadline:
                raise BuildTimeout(scene_id, str(status), float(s.get("progress") or 0.0))
            time.sleep(poll_interval)

    # -- frames ----------------------------------------------------------------------
    def frame(self, scene_id: str, **params) -> Frame:
        """``GET /v1/scenes/{id}/frame``; keyword arguments as :func:`frame_params`."""
        return self._frame(f"/v1/scenes/{_seg(scene_id)}/frame", frame_params(**params))

    def _frame(self, path: str, query: Mapping[str, object]) -> Frame:
        r = self.request("GET", path, query=query)
        return Frame(r.body, r.headers.get("content-type", ""), r.headers.get("x-photonmap-cache"),
                     parse_server_timing(r.headers.get("server-timing")), r.headers)

    # -- camera paths ----------------------------------------------------------------
    def create_path(self, scene_id: str, *, keyframes: Sequence[Mapping] | None = None,
                    frames: int | None = None, poses: Sequence[Mapping] | None = None) -> dict:
        """Posts keyframes (+ frame count) or explicit poses; returns the path JSON."""
        if (keyframes is None) == (poses is None):
            raise ValueError("give either keyframes (with frames) or poses")
        if keyframes is not None:
            if frames is None:
                raise ValueError("keyframes need a frame count")
            body = {"keyframes": list(keyframes), "frames": frames}
        else:
            body = {"poses": list(poses)}
        return self.create_path_from_body(scene_id, body)

    def create_path_from_body(self, scene_id: str, body: Mapping) -> dict:
        r = self.request("POST", f"/v1/scenes/{_seg(scene_id)}/paths",
                         body=json.dumps(body).encode("utf-8"), content_type="application/json")
        return r.json()

    def path(self, scene_id: str, path_id: str) -> dict:
        return self.request("GET", f"/v1/scenes/{_seg(scene_id)}/paths/{_seg(path_id)}").json()

    def path_frame(self, scene_id: str, path_id: str, index: int, **params) -> Frame:
        """Frame ``index`` of a path; ``params`` are render/output settings only."""
        if any(k in params for k in ("camera", "eye", "target", "up", "yfov")):
            raise ValueError("a path frame's camera comes from the path")
        return self._frame(f"/v1/scenes/{_seg(scene_id)}/paths/{_seg(path_id)}/frames/{int(index)}",
                           frame_params(**params))

    def path_frames(self, scene_id: str, path_id: str, indices: Iterable[int] | None = None, *,
                    max_workers: int = 4, on_frame: Callable[[int, Frame], None] | None = None,
                    **params) -> list[Frame]:
        """Fetches path frames in parallel on at most ``max_workers`` threads.

        Returns the frames in the order of ``indices`` (all frames by
        default). ``on_frame(i, frame)`` runs on the calling thread as each
        frame arrives, so it may write files or draw progress. The first error
        cancels the frames not yet started and is raised.
        """
        if max_workers < 1:
            raise ValueError("max_workers must be at least 1")
        if indices is None:
            indices = range(int(self.path(scene_id, path_id)["frames"]))
        order = list(indices)
        results: dict[int, Frame] = {}
        with ThreadPoolExecutor(max_workers=max_workers, thread_name_prefix="photonmap-frame") as pool:
            pending = {pool.submit(self.path_frame, scene_id, path_id, i, **params): i for i in order}
            try:
                while pending:
                    done, _ = wait(pending, return_when=FIRST_EXCEPTION)
                    for fut in done:
                        i = pending.pop(fut)
                        results[i] = fut.result()  # raises the frame's error
                        if on_frame:
                            on_frame(i, results[i])
            except BaseException:
                for fut in pending:
                    fut.cancel()
                raise
        return [results[i] for i in order]


def _seg(s: str) -> str:
    """One URL path segment, escaped (an id never contains '/')."""
    return urllib.parse.quote(str(s), safe="")


__all__ = ["Client", "Frame", "Upload", "Response", "ApiError", "DEFAULT_SERVER", "LAYERS",
           "PHOTON_SETTINGS", "RENDER_SETTINGS", "build_query", "frame_params", "parse_metrics",
           "parse_server_timing", "scene_content_type"]

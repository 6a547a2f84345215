"""HTTP client for photonmapd (the v1 contract in docs/api.md), on the standard
library only (http.client keep-alive connections)."""

from __future__ import annotations

import http.client
import json
import math
import os
import socket
import threading
import time
import urllib.parse
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from concurrent.futures import FIRST_EXCEPTION, ThreadPoolExecutor, wait
from dataclasses import dataclass, field

from . import __version__, arrays, png_codec
from .camera_path import format_vec3
from .glb_pack import needs_packing, pack_glb
from .errors import (ApiError, BuildFailed, BuildTimeout, NotReady, PhotonmapError, QueueFull,
                     ServerUnreachable, error_from_response)

DEFAULT_SERVER = "http://127.0.0.1:8080"

#: PhotonSettings field names accepted as upload query parameters.
PHOTON_SETTINGS = ("global_photons", "caustic_photons", "max_depth", "global_k", "global_radius",
                   "irradiance_stride", "seed", "caustics", "global_map", "quality")
#: Quality presets (``quality=`` on uploads and frames).
QUALITIES = ("preview", "default", "final")
#: What ``quality=`` takes on frames: the presets, and ``converge`` (the
#: default preset's settings refined by progressive passes, one image back).
FRAME_QUALITIES = QUALITIES + ("converge",)
#: PNG tone curves (``tonemap=``): clip at 1, or the filmic ACES fit.
TONE_CURVES = ("clip", "aces")
#: RenderSettings field names accepted by the frame routes.
RENDER_SETTINGS = ("width", "height", "spp", "gather_rays", "area_samples", "caustic_k",
                   "caustic_radius", "glossy_samples", "max_specular_depth", "seed")
# The names of the library's kLayers table (the scene resource's "layers"),
# so --layer fails before a request; a service test keeps them equal.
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
    layer: str = "combined"                 # the layer a PNG frame shows (an EXR has them all)

    @property
    def format(self) -> str:
        return "exr" if "exr" in self.content_type else "png"

    def _header_float(self, name: str) -> float | None:
        for key, value in self.headers.items():
            if key.lower() == name:
                try:
                    return float(value)
                except ValueError:
                    return None
        return None

    @property
    def error(self) -> float | None:
        """The frame's own estimate of its RMSE against the converged image
        (linear RGB, X-Photonmap-Error); None from a server that sends none."""
        return self._header_float("x-photonmap-error")

    @property
    def predicted_seconds(self) -> float | None:
        """What the server predicted the frame would take (X-Photonmap-Predicted-Seconds)."""
        return self._header_float("x-photonmap-predicted-seconds")

    @property
    def stopped_by(self) -> str | None:
        """The rule that ended the frame's sampling: samples, target_error,
        time_budget, error_floor or round_limit (X-Photonmap-Stopped-By); of
        a progressive frame's passes: max_passes, target_error, time_budget
        or quota (only on the last refinement of a stream)."""
        for key, value in self.headers.items():
            if key.lower() == "x-photonmap-stopped-by":
                return value
        return None

    @property
    def passes(self) -> int | None:
        """Progressive passes averaged in this image (X-Photonmap-Pass of a
        streamed refinement, X-Photonmap-Passes of a converged frame)."""
        v = self._header_float("x-photonmap-pass")
        if v is None:
            v = self._header_float("x-photonmap-passes")
        return None if v is None else int(v)

    @property
    def elapsed_seconds(self) -> float | None:
        """Seconds from the frame being queued (after any wait for its build)
        to this refinement (X-Photonmap-Elapsed-Seconds)."""
        return self._header_float("x-photonmap-elapsed-seconds")

    @property
    def last(self) -> bool:
        """Whether this is a stream's last refinement (it says what stopped it)."""
        return self.stopped_by is not None

    def save(self, path: str | os.PathLike) -> None:
        with open(path, "wb") as f:
            f.write(self.data)

    def to_numpy(self, layer: str = "combined"):
        """The layer as a float32 ``(H, W, 3)`` numpy array of linear values.

        From an EXR frame: the values as rendered, any layer of the file
        (also ``albedo``, ``normal``, and ``Z`` as ``(H, W)`` with ``aux=True``).
        From a PNG frame: its 8-bit sRGB pixels decoded back to linear (after
        the server's exposure and tone curve). Needs the ``[numpy]`` extra.
        """
        if self.format == "exr":
            return arrays.exr_to_numpy(self.data, layer)
        if layer != self.layer:
            raise ValueError(f"this PNG frame shows layer {self.layer!r}, not {layer!r}; "
                             "fetch format='exr' for every layer")
        return arrays.png_to_numpy(self.data)

    def _repr_png_(self) -> bytes | None:
        """Notebooks show the frame; an EXR as its combined layer, clipped, sRGB."""
        if self.format == "png":
            return self.data
        try:
            import numpy as np
            rgb = self.to_numpy()
        except ImportError:
            return None
        v = np.clip(np.nan_to_num(rgb, nan=0.0, posinf=1.0), 0.0, 1.0)
        v = np.where(v <= 0.0031308, 12.92 * v, 1.055 * v ** (1 / 2.4) - 0.055)
        px = np.round(v * 255).astype(np.uint8)
        return png_codec.encode(px.shape[1], px.shape[0], 3, px.tobytes())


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


def lighting_params(environment=None, default_light: bool | None = None) -> dict[str, str]:
    """The upload's light parameters: ``environment`` a constant radiance
    (one number for grey, or ``(r, g, b)``, each >= 0) and ``default_light``
    (False: a scene with no light stays black instead of getting the server's
    uniform white environment). ``None`` leaves either to the server."""
    out: dict[str, str] = {}
    if environment is not None:
        rgb = (environment,) * 3 if isinstance(environment, (int, float)) else tuple(environment)
        if len(rgb) != 3 or not all(isinstance(c, (int, float)) and not isinstance(c, bool) and
                                    math.isfinite(c) and c >= 0 for c in rgb):
            raise ValueError(f"environment is a radiance R,G,B of three finite numbers >= 0 (or one for grey), "
                             f"got {environment!r}")
        out["environment"] = format_vec3(rgb)
    if default_light is not None:
        if not isinstance(default_light, bool):
            raise ValueError(f"default_light is True or False, got {default_light!r}")
        out["default_light"] = "true" if default_light else "false"
    return out


def build_query(params: Mapping[str, object]) -> str:
    """URL query from params, dropping None; vectors as ``x,y,z`` with bare commas."""
    items = [(k, _query_value(v)) for k, v in params.items() if v is not None]
    return urllib.parse.urlencode(items, safe=",")


def frame_params(*, camera: int | None = None, eye: Sequence[float] | None = None,
                 target: Sequence[float] | None = None, up: Sequence[float] | None = None,
                 yfov: float | None = None, layer: str | None = None, format: str | None = None,
                 wait: float | None = None, quality: str | None = None, exposure: float | None = None,
                 tonemap: str | None = None, aux: bool | None = None,
                 region: Sequence[int] | None = None, target_error: float | None = None,
                 time_budget: float | None = None, max_passes: int | None = None,
                 **render_settings) -> dict[str, object]:
    """Query parameters of the frame routes; checks what the client can check.

    ``quality`` a preset (baseline for the render settings), ``exposure`` and
    ``tonemap`` (clip|aces) shape a PNG, ``aux=True`` adds albedo/normal/Z to
    an EXR, ``region=(x0, y0, x1, y1)`` asks for a tile of the frame.
    ``target_error=E`` adds rounds of samples until the frame's estimated
    RMSE is at most E; ``time_budget=S`` stops before a round would end
    past S seconds (``Frame.stopped_by`` says which rule ended it).
    ``quality="converge"`` refines the frame by progressive passes until
    ``max_passes``, ``target_error`` or ``time_budget`` (which then bound the
    passes) and answers the last one.
    """
    for name, value in (("target_error", target_error), ("time_budget", time_budget)):
        if value is not None and not (isinstance(value, (int, float)) and 0 < value <= 1e6):
            raise ValueError(f"{name} must be a number in (0, 1e6], got {value!r}")
    if max_passes is not None and not (isinstance(max_passes, int) and not isinstance(max_passes, bool)
                                       and 1 <= max_passes <= 100_000):
        raise ValueError(f"max_passes must be an integer in [1, 100000], got {max_passes!r}")
    if quality is not None and quality not in FRAME_QUALITIES:
        raise ValueError(f"unknown quality {quality!r}; one of {', '.join(FRAME_QUALITIES)}")
    if exposure is not None and not (isinstance(exposure, (int, float)) and 0 < exposure <= 1e6):
        raise ValueError(f"exposure must be a number in (0, 1e6], got {exposure!r}")
    if tonemap is not None and tonemap not in TONE_CURVES:
        raise ValueError(f"unknown tonemap {tonemap!r}; one of {', '.join(TONE_CURVES)}")
    if aux and format != "exr":
        raise ValueError("aux layers come in EXR frames only: add format='exr'")
    if region is not None and len(region) != 4:
        raise ValueError("region is (x0, y0, x1, y1)")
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
    params.update({"layer": layer, "format": format, "wait": wait, "quality": quality, "exposure": exposure,
                   "tonemap": tonemap, "aux": aux, "target_error": target_error, "time_budget": time_budget,
                   "max_passes": max_passes,
                   "region": ",".join(str(int(v)) for v in region) if region is not None else None})
    return {k: v for k, v in params.items() if v is not None}


class Client:
    """A photonmapd client. Thread-safe: each thread keeps one keep-alive
    connection to the server for all its requests (``close()`` ends them).

    ``retries``: how many times a request answered 429 (queue_full) or 503
    (not_ready, busy, draining) is retried after the server's ``Retry-After``
    (capped by ``max_retry_wait`` seconds) before the typed error is raised.
    503 ``timeout`` (RenderTimeout) and ``out_of_memory`` (OutOfMemory) are
    raised at once: the same request would fail the same way.

    ``token``: sent as ``Authorization: Bearer TOKEN`` on every request, for a
    server started with ``--auth-tokens`` (401 raises ``Unauthorized``). It is
    kept out of ``repr`` and error messages.
    """

    def __init__(self, server: str = DEFAULT_SERVER, *, timeout: float = 120.0, retries: int = 3,
                 max_retry_wait: float = 5.0, token: str | None = None):
        if token is not None and (not token or any(c.isspace() or not c.isprintable() for c in token)):
            raise ValueError("token must be a non-empty string without spaces or control characters")
        self._token = token
        self.server = server.rstrip("/")
        self.timeout = timeout
        self.retries = retries
        self.max_retry_wait = max_retry_wait
        parts = urllib.parse.urlsplit(self.server)
        if parts.scheme not in ("http", "https") or not parts.hostname:
            raise ValueError(f"server must be http(s)://host[:port], got {server!r}")
        self._scheme, self._host, self._port, self._prefix = parts.scheme, parts.hostname, parts.port, parts.path
        self._local = threading.local()
        self._connections: list[http.client.HTTPConnection] = []
        self._connections_lock = threading.Lock()

    def close(self) -> None:
        """Closes every keep-alive connection (they reopen on the next request)."""
        with self._connections_lock:
            for c in self._connections:
                c.close()

    def __enter__(self) -> "Client":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # -- transport -----------------------------------------------------------------
    def request(self, method: str, path: str, *, query: Mapping[str, object] | None = None,
                body: bytes | None = None, content_type: str | None = None,
                retry: bool = True) -> Response:
        """One request; non-2xx answers raise the typed ApiError."""
        url = self.server + path  # the prefix of self.server stays in the request target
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

    def _connection(self) -> http.client.HTTPConnection:
        conn = getattr(self._local, "conn", None)
        if conn is None:
            cls = http.client.HTTPSConnection if self._scheme == "https" else http.client.HTTPConnection
            conn = cls(self._host, self._port, timeout=self.timeout)
            self._local.conn = conn
            with self._connections_lock:
                self._connections.append(conn)
        return conn

    def _send(self, method: str, url: str, body: bytes | None, content_type: str | None) -> Response:
        headers = {"User-Agent": f"photonmap_client/{__version__}", "Accept": "*/*"}
        if self._token is not None:
            headers["Authorization"] = f"Bearer {self._token}"
        if content_type:
            headers["Content-Type"] = content_type
        parts = urllib.parse.urlsplit(url)
        target = parts.path + ("?" + parts.query if parts.query else "")
        for attempt in (0, 1):
            conn = self._connection()
            reused = conn.sock is not None
            try:
                conn.request(method, target, body=body, headers=headers)
                resp = conn.getresponse()
                data = resp.read()
            except (http.client.RemoteDisconnected, ConnectionResetError, BrokenPipeError) as e:
                conn.close()
                # The server closed an idle keep-alive connection before reading this
                # request: it never ran, so it is sent once more on a fresh connection.
                if reused and attempt == 0:
                    continue
                raise ServerUnreachable(f"{method} {url}: {e}") from None
            except (socket.timeout, TimeoutError, OSError, http.client.HTTPException) as e:
                conn.close()
                raise ServerUnreachable(f"{method} {url}: {e}") from None
            if resp.will_close:
                conn.close()
            got = {k.lower(): v for k, v in resp.getheaders()}
            if resp.status >= 400:
                raise error_from_response(resp.status, data, method=method, url=url,
                                          retry_after=got.get("retry-after"))
            return Response(resp.status, got, data)
        raise AssertionError("unreachable")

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
                     name: str | None = None, environment=None, default_light: bool | None = None,
                     **photon_settings) -> Upload:
        """Posts a scene: a ``.glb`` or ``.gltf`` file name, or its bytes.

        A ``.gltf`` whose buffers or images are separate files is packed into
        one GLB first (the server reads no files an upload names). ``name``
        labels the scene in listings and the web viewer (default: the file
        name). ``environment`` (a radiance: one number or ``(r, g, b)``) puts
        a constant environment light around the scene; ``default_light=False``
        leaves a scene without lights black (see :func:`lighting_params`);
        both are part of the scene id. ``photon_settings`` are PhotonSettings
        fields (``global_photons=20000``, ``caustics="off"``,
        ``quality="preview"``); ``None`` values are left to the server.
        A ``.gltf`` naming a file that cannot be read raises ``PackError``.
        """
        unknown = set(photon_settings) - set(PHOTON_SETTINGS)
        if unknown:
            raise ValueError(f"unknown photon setting(s): {', '.join(sorted(unknown))}")
        q = photon_settings.get("quality")
        if q is not None and q not in QUALITIES:
            raise ValueError(f"unknown quality {q!r}; one of {', '.join(QUALITIES)}")
        lighting = lighting_params(environment, default_light)
        if isinstance(scene, (bytes, bytearray, memoryview)):
            data, path = bytes(scene), None
        else:
            path = os.fspath(scene)
            with open(path, "rb") as f:
                data = f.read()
            if name is None:
                name = os.path.basename(path)
            if path.lower().endswith(".gltf") and not content_type and _gltf_needs_packing(data):
                data, path = pack_glb(path), path[:-5] + ".glb"
        ctype = content_type or scene_content_type(path, data)
        query = {**photon_settings, **lighting, "name": name}
        r = self.request("POST", "/v1/scenes", query=query, body=data, content_type=ctype)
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
    def estimate(self, scene_id: str, **params) -> dict:
        """``GET /v1/scenes/{id}/estimate``: what a frame with these parameters
        (as :func:`frame_params`) would cost and how close it would come —
        ``build_seconds``, ``build_bytes``, ``frame_seconds``, ``rmse`` and
        more — without rendering anything."""
        return self.request("GET", f"/v1/scenes/{_seg(scene_id)}/estimate", query=frame_params(**params)).json()

    def frame(self, scene_id: str, **params) -> Frame:
        """``GET /v1/scenes/{id}/frame``; keyword arguments as :func:`frame_params`."""
        return self._frame(f"/v1/scenes/{_seg(scene_id)}/frame", frame_params(**params))

    def frames_progressive(self, scene_id: str, **params) -> Iterator[Frame]:
        """``GET /v1/scenes/{id}/frame?progressive=1``: yields each refinement
        as the server sends it, a :class:`Frame` whose ``passes``, ``error``
        and ``elapsed_seconds`` say how far it came; the last one has
        ``stopped_by`` set. Keyword arguments as :func:`frame_params`; the
        passes stop at ``max_passes``, ``target_error`` or ``time_budget``
        (the server's default 30 s, cut to its --max-progressive-seconds).

        The stream has a connection of its own: closing the generator (or
        leaving the loop and dropping it) closes that connection, and the
        server stops the passes within one.
        """
        query = frame_params(**params)
        if query.get("quality") == "converge":
            raise ValueError("quality='converge' answers one frame; use frame() for it")
        query["progressive"] = 1
        url = f"{self.server}/v1/scenes/{_seg(scene_id)}/frame?{build_query(query)}"
        layer = str(query.get("layer") or "combined")
        attempt = 0
        while True:
            conn, resp = self._open_stream(url)
            try:
                if resp.status >= 400:
                    data = resp.read()
                    raise error_from_response(resp.status, data, method="GET", url=url,
                                              retry_after=resp.getheader("retry-after"))
                break
            except (QueueFull, NotReady) as e:
                conn.close()
                if attempt >= self.retries:
                    raise
                attempt += 1
                delay = e.retry_after if e.retry_after is not None else 0.5 * attempt
                time.sleep(min(max(delay, 0.05), self.max_retry_wait))
            except BaseException:
                conn.close()
                raise
        try:
            stream_headers = {k.lower(): v for k, v in resp.getheaders()}
            boundary = multipart_boundary(stream_headers.get("content-type", ""))
            read = resp.read1 if hasattr(resp, "read1") else resp.read
            try:
                for headers, body in iter_multipart(lambda: read(65536), boundary):
                    merged = {**stream_headers, **headers}
                    yield Frame(body, headers.get("content-type", ""), stream_headers.get("x-photonmap-cache"),
                                {}, merged, layer)
            except (socket.timeout, TimeoutError, OSError, http.client.HTTPException) as e:
                raise ServerUnreachable(f"GET {url}: {e}") from None
        finally:
            conn.close()

    def _open_stream(self, url: str):
        headers = {"User-Agent": f"photonmap_client/{__version__}", "Accept": "multipart/x-mixed-replace, */*"}
        if self._token is not None:
            headers["Authorization"] = f"Bearer {self._token}"
        parts = urllib.parse.urlsplit(url)
        cls = http.client.HTTPSConnection if self._scheme == "https" else http.client.HTTPConnection
        conn = cls(self._host, self._port, timeout=self.timeout)
        try:
            conn.request("GET", parts.path + "?" + parts.query, headers=headers)
            return conn, conn.getresponse()
        except (socket.timeout, TimeoutError, OSError, http.client.HTTPException) as e:
            conn.close()
            raise ServerUnreachable(f"GET {url}: {e}") from None

    def _frame(self, path: str, query: Mapping[str, object]) -> Frame:
        r = self.request("GET", path, query=query)
        return Frame(r.body, r.headers.get("content-type", ""), r.headers.get("x-photonmap-cache"),
                     parse_server_timing(r.headers.get("server-timing")), r.headers,
                     str(query.get("layer") or "combined"))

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


def multipart_boundary(content_type: str) -> str:
    """The boundary of a ``multipart/...; boundary=B`` Content-Type."""
    kind, _, rest = content_type.partition(";")
    if not kind.strip().lower().startswith("multipart/"):
        raise PhotonmapError(f"expected a multipart stream, got Content-Type {content_type!r}")
    for param in rest.split(";"):
        key, _, value = param.strip().partition("=")
        if key.strip().lower() == "boundary" and value.strip():
            return value.strip().strip('"')
    raise PhotonmapError(f"multipart Content-Type without a boundary: {content_type!r}")


def iter_multipart(read: Callable[[], bytes], boundary: str) -> Iterator[tuple[dict[str, str], bytes]]:
    """The parts of a multipart body, as ``(headers, body)`` with lower-case
    header names, read incrementally: ``read()`` returns the next bytes
    (``b""`` at the end). A part's length comes from its Content-Length
    when it has one, else from the next delimiter. Ends at the closing
    delimiter or when the bytes end."""
    delim = b"--" + boundary.encode("ascii")
    buf = bytearray()
    done = False

    def more() -> bool:
        nonlocal done
        if done:
            return False
        chunk = read()
        if not chunk:
            done = True
            return False
        buf.extend(chunk)
        return True

    while True:
        # The next delimiter line (anything before it is preamble or the CRLF ending a part).
        while True:
            i = buf.find(delim)
            if i >= 0 and len(buf) >= i + len(delim) + 2:
                break
            if not more():
                return
        del buf[:i + len(delim)]
        if buf.startswith(b"--"):
            return
        while True:
            end = buf.find(b"\r\n\r\n")
            if end >= 0:
                break
            if not more():
                return
        head = bytes(buf[:end]).decode("latin-1")
        del buf[:end + 4]
        headers: dict[str, str] = {}
        for line in head.split("\r\n"):
            key, sep, value = line.partition(":")
            if sep:
                headers[key.strip().lower()] = value.strip()
        length = headers.get("content-length")
        if length is not None and length.isdigit():
            n = int(length)
            while len(buf) < n:
                if not more():
                    return
            body = bytes(buf[:n])
            del buf[:n]
        else:
            while True:
                j = buf.find(b"\r\n" + delim)
                if j >= 0:
                    break
                if not more():
                    return
            body = bytes(buf[:j])
            del buf[:j]
        yield headers, body


def _gltf_needs_packing(data: bytes) -> bool:
    try:
        doc = json.loads(data.decode("utf-8"))
    except (UnicodeDecodeError, ValueError):
        return False  # the server names what is wrong with it
    return isinstance(doc, dict) and needs_packing(doc)


def _seg(s: str) -> str:
    """One URL path segment, escaped (an id never contains '/')."""
    return urllib.parse.quote(str(s), safe="")


__all__ = ["Client", "Frame", "Upload", "Response", "ApiError", "DEFAULT_SERVER", "LAYERS", "QUALITIES",
           "FRAME_QUALITIES", "iter_multipart", "multipart_boundary",
           "TONE_CURVES",
           "PHOTON_SETTINGS", "RENDER_SETTINGS", "build_query", "frame_params", "lighting_params", "parse_metrics",
           "parse_server_timing", "scene_content_type"]

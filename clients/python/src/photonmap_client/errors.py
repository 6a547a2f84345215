"""Typed exceptions for photonmapd answers.

Every error answer of photonmapd is ``{"error": {"code": ..., "message": ...}}``
(docs/api.md); :func:`error_from_response` turns it into the subclass of
:class:`ApiError` registered for that code, so callers can ``except NotFound``.
"""

from __future__ import annotations

import json


class PhotonmapError(Exception):
    """Base of every exception this package raises."""


class ServerUnreachable(PhotonmapError):
    """The server could not be reached at all (refused, DNS, socket timeout)."""


class BuildFailed(PhotonmapError):
    """A scene's photon-map build ended with status ``failed``."""

    def __init__(self, scene_id: str, code: str, message: str):
        super().__init__(f"scene {scene_id} failed to build: {code}: {message}")
        self.scene_id = scene_id
        self.code = code
        self.message = message


class BuildTimeout(PhotonmapError):
    """A scene was still not ready when the caller's deadline passed."""

    def __init__(self, scene_id: str, status: str, progress: float):
        super().__init__(f"scene {scene_id} still {status} ({progress:.0%}) at the deadline")
        self.scene_id = scene_id
        self.status = status
        self.progress = progress


class ApiError(PhotonmapError):
    """An HTTP error answer; carries the server's code and message."""

    #: The ``error.code`` this class stands for (``None`` on the base class).
    code_name: str | None = None

    def __init__(self, status: int, code: str, message: str, *, method: str = "", url: str = "",
                 retry_after: float | None = None):
        where = f" ({method} {url})" if method or url else ""
        super().__init__(f"HTTP {status} {code}: {message}{where}")
        self.status = status
        self.code = code
        self.message = message
        self.method = method
        self.url = url
        self.retry_after = retry_after


class BadRequest(ApiError):
    code_name = "bad_request"


class Unauthorized(ApiError):
    """401 ``unauthorized``: the server runs with ``--auth-tokens`` and the
    request carried no token or one it does not know (``Client(token=...)``,
    ``$PHOTONMAP_TOKEN`` or ``--token-file``)."""
    code_name = "unauthorized"


class NotFound(ApiError):
    code_name = "not_found"


class MethodNotAllowed(ApiError):
    code_name = "method_not_allowed"


class Conflict(ApiError):
    code_name = "conflict"


class PayloadTooLarge(ApiError):
    code_name = "payload_too_large"


class UnsupportedMediaType(ApiError):
    code_name = "unsupported_media_type"


class InvalidScene(ApiError):
    code_name = "invalid_scene"


class QueueFull(ApiError):
    code_name = "queue_full"


class NotReady(ApiError):
    code_name = "not_ready"


class InternalError(ApiError):
    code_name = "internal"


class RenderTimeout(ApiError):
    """503 ``timeout``: the frame took longer than the server's --request-timeout.
    Not retried: the same request would take as long again."""
    code_name = "timeout"


class OutOfMemory(ApiError):
    """503 ``out_of_memory``: the server could not allocate for this request.
    Not retried: ask for fewer pixels or photons."""
    code_name = "out_of_memory"


_BY_CODE: dict[str, type[ApiError]] = {
    cls.code_name: cls
    for cls in (BadRequest, Unauthorized, NotFound, MethodNotAllowed, Conflict, PayloadTooLarge,
                UnsupportedMediaType, InvalidScene, QueueFull, NotReady, InternalError, RenderTimeout,
                OutOfMemory)
}

# When the body is not the documented JSON (a proxy in between, a crash),
# fall back on the status code.
_BY_STATUS: dict[int, type[ApiError]] = {
    400: BadRequest, 401: Unauthorized, 404: NotFound, 405: MethodNotAllowed, 409: Conflict,
    413: PayloadTooLarge, 415: UnsupportedMediaType, 422: InvalidScene,
    429: QueueFull, 503: NotReady, 500: InternalError,
}


def parse_retry_after(value: str | None) -> float | None:
    """Seconds from a ``Retry-After`` header (delta-seconds form only)."""
    if value is None:
        return None
    try:
        seconds = float(value.strip())
    except ValueError:
        return None
    return seconds if seconds >= 0 else None


def error_from_response(status: int, body: bytes, *, method: str = "", url: str = "",
                        retry_after: str | None = None) -> ApiError:
    """The typed exception for one error answer."""
    code, message = None, None
    try:
        err = json.loads(body.decode("utf-8")).get("error", {})
        code, message = err.get("code"), err.get("message")
    except (ValueError, AttributeError, UnicodeDecodeError):
        pass
    if not isinstance(code, str):
        code = None
    if not isinstance(message, str):
        text = body.decode("utf-8", "replace").strip()
        message = text[:500] if text else "(no error body)"
    cls = _BY_CODE.get(code) if code else None
    if cls is None:
        cls = _BY_STATUS.get(status, ApiError)
    if code is None:
        code = cls.code_name or f"http_{status}"
    return cls(status, code, message, method=method, url=url,
               retry_after=parse_retry_after(retry_after))

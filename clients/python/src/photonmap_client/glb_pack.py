"""Packs a multi-file glTF (``.gltf`` + ``.bin`` buffers + image files) into
one GLB, so it can be uploaded: photonmapd accepts only self-contained scenes
(it never reads files named by an upload).

Every buffer becomes a slice of the GLB's one BIN chunk (bufferViews are
re-pointed and shifted), every image given by a file ``uri`` becomes a
bufferView with its ``mimeType``; ``data:`` URIs are decoded into the chunk
too. The JSON is otherwise kept as it is.
"""

from __future__ import annotations

import base64
import json
import os
import struct
import urllib.parse
from pathlib import Path

from .errors import PhotonmapError

_IMAGE_TYPES = {".png": "image/png", ".jpg": "image/jpeg", ".jpeg": "image/jpeg", ".webp": "image/webp",
                ".ktx2": "image/ktx2"}
_ALIGN = 8  # every slice starts 8-byte aligned (accessors need at most 4)


class PackError(PhotonmapError, ValueError):
    """The glTF cannot be packed (a missing or unsafe file, bad JSON); the
    message is one line naming the file."""


def needs_packing(doc: dict) -> bool:
    """True when some buffer or image names a file rather than a data: URI."""
    for item in list(doc.get("buffers", [])) + list(doc.get("images", [])):
        uri = item.get("uri") if isinstance(item, dict) else None
        if isinstance(uri, str) and not uri.startswith("data:"):
            return True
    return False


def _read_uri(uri: str, base: Path) -> bytes:
    if uri.startswith("data:"):
        head, _, payload = uri.partition(",")
        return base64.b64decode(payload) if head.endswith(";base64") else urllib.parse.unquote_to_bytes(payload)
    parsed = urllib.parse.urlparse(uri)
    if parsed.scheme or parsed.netloc:
        raise PackError(f"uri {uri!r}: only relative file names and data: URIs can be packed")
    path = (base / urllib.parse.unquote(parsed.path)).resolve()
    try:
        return path.read_bytes()
    except OSError as e:
        raise PackError(f"uri {uri!r}: {e.strerror or e} ({path})") from None


def pack_glb(gltf_path: str | os.PathLike) -> bytes:
    """The GLB bytes of a ``.gltf`` file and the files it references."""
    path = Path(gltf_path)
    try:
        doc = json.loads(path.read_bytes().decode("utf-8"))
    except (OSError, UnicodeDecodeError, ValueError) as e:
        raise PackError(f"{path}: not a readable glTF JSON file: {e}") from None
    if not isinstance(doc, dict):
        raise PackError(f"{path}: the glTF JSON is not an object")
    base = path.parent
    chunk = bytearray()

    def append(data: bytes) -> int:
        chunk.extend(b"\0" * (-len(chunk) % _ALIGN))
        offset = len(chunk)
        chunk.extend(data)
        return offset

    # Buffers -> slices of the one chunk; bufferViews shift by their buffer's offset.
    offsets = []
    for i, buf in enumerate(doc.get("buffers", [])):
        uri = buf.get("uri")
        if uri is None:
            raise PackError(f"{path}: buffer {i} has no uri (a .gltf cannot hold a GLB's BIN chunk)")
        data = _read_uri(uri, base)
        declared = int(buf.get("byteLength", len(data)))
        if len(data) < declared:
            raise PackError(f"{path}: buffer {i} ({uri}) has {len(data)} bytes, byteLength says {declared}")
        offsets.append(append(data[:declared]))
    views = doc.setdefault("bufferViews", [])
    for view in views:
        b = view.get("buffer", 0)
        if not isinstance(b, int) or not 0 <= b < len(offsets):
            raise PackError(f"{path}: a bufferView names buffer {b} of {len(offsets)}")
        view["buffer"] = 0
        view["byteOffset"] = int(view.get("byteOffset", 0)) + offsets[b]

    # Images named by a uri -> bufferViews of the chunk.
    for i, image in enumerate(doc.get("images", [])):
        uri = image.get("uri")
        if not isinstance(uri, str):
            continue
        data = _read_uri(uri, base)
        mime = image.get("mimeType")
        if not mime:
            mime = uri[5:uri.index(";")] if uri.startswith("data:") and ";" in uri else \
                _IMAGE_TYPES.get(os.path.splitext(urllib.parse.urlparse(uri).path)[1].lower())
        if not mime:
            raise PackError(f"{path}: image {i} ({uri}): unknown image type, give it a mimeType")
        views.append({"buffer": 0, "byteOffset": append(data), "byteLength": len(data)})
        image.pop("uri")
        image["bufferView"] = len(views) - 1
        image["mimeType"] = mime
    if not views:
        doc.pop("bufferViews")

    chunk.extend(b"\0" * (-len(chunk) % 4))
    if chunk:
        doc["buffers"] = [{"byteLength": len(chunk)}]
    else:
        doc.pop("buffers", None)
    js = json.dumps(doc, separators=(",", ":")).encode("utf-8")
    js += b" " * (-len(js) % 4)
    parts = [struct.pack("<I4s", len(js), b"JSON"), js]
    if chunk:
        parts += [struct.pack("<I4s", len(chunk), b"BIN\0"), bytes(chunk)]
    body = b"".join(parts)
    return struct.pack("<4sII", b"glTF", 2, 12 + len(body)) + body

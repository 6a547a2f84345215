"""Scene inputs for the service tests: the shared Cornell box as glTF and as
GLB, variants with a different seed, and broken or unsafe uploads."""

from __future__ import annotations

import base64
import copy
import json
import struct


def load_gltf(path) -> dict:
    with open(path) as f:
        return json.load(f)


def to_bytes(doc: dict) -> bytes:
    return json.dumps(doc).encode()


def to_glb(doc: dict) -> bytes:
    """A GLB with the (single) data-URI buffer moved into the BIN chunk."""
    doc = copy.deepcopy(doc)
    assert len(doc["buffers"]) == 1
    uri = doc["buffers"][0].pop("uri")
    binary = base64.b64decode(uri.split(",", 1)[1])
    binary += b"\0" * (-len(binary) % 4)
    doc["buffers"][0]["byteLength"] = len(binary)
    text = json.dumps(doc).encode()
    text += b" " * (-len(text) % 4)
    total = 12 + 8 + len(text) + 8 + len(binary)
    return (struct.pack("<4sII", b"glTF", 2, total) + struct.pack("<I4s", len(text), b"JSON") + text +
            struct.pack("<I4s", len(binary), b"BIN\0") + binary)


def with_buffer_uri(doc: dict, uri: str) -> dict:
    d = copy.deepcopy(doc)
    d["buffers"][0]["uri"] = uri
    return d


def with_bad_accessor(doc: dict) -> dict:
    """The first primitive's indices point past the last accessor."""
    d = copy.deepcopy(doc)
    d["meshes"][0]["primitives"][0]["indices"] = len(d["accessors"]) + 5
    return d


def with_accessor_past_buffer(doc: dict) -> dict:
    """An accessor whose count runs past the end of its buffer view."""
    d = copy.deepcopy(doc)
    d["accessors"][0]["count"] = 10**9
    return d

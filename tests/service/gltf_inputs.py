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


def instanced_mesh(triangles: int, nodes: int) -> dict:
    """One mesh of `triangles` small triangles (a strip of quads, indexed) placed
    on `nodes` nodes, with a point light: small to upload, `triangles * nodes`
    triangles once instanced (a small upload that loads into a huge scene)."""
    quads = (triangles + 1) // 2
    positions = bytearray()
    for q in range(quads + 1):
        x = q * 0.01
        positions += struct.pack("<6f", x, 0.0, 0.0, x, 0.01, 0.0)
    indices = bytearray()
    for q in range(quads):
        a, b, c, d = 2 * q, 2 * q + 1, 2 * q + 2, 2 * q + 3
        indices += struct.pack("<6I", a, c, b, b, c, d)
    n_vertices = 2 * (quads + 1)
    data = bytes(positions) + bytes(indices)
    xmax = quads * 0.01
    return {
        "asset": {"version": "2.0"},
        "extensionsUsed": ["KHR_lights_punctual"],
        "extensions": {"KHR_lights_punctual": {"lights": [{"type": "point", "intensity": 10.0}]}},
        "scene": 0,
        "scenes": [{"nodes": list(range(nodes + 1))}],
        "nodes": [{"mesh": 0, "translation": [0.0, 0.02 * i, 0.0]} for i in range(nodes)] +
                 [{"extensions": {"KHR_lights_punctual": {"light": 0}}, "translation": [0.0, 0.0, 2.0]}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": n_vertices, "type": "VEC3",
             "min": [0.0, 0.0, 0.0], "max": [xmax, 0.01, 0.0]},
            {"bufferView": 1, "componentType": 5125, "count": 6 * quads, "type": "SCALAR"},
        ],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": len(positions)},
            {"buffer": 0, "byteOffset": len(positions), "byteLength": len(indices)},
        ],
        "buffers": [{"byteLength": len(data),
                     "uri": "data:application/octet-stream;base64," + base64.b64encode(data).decode()}],
    }

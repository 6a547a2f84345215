#!/usr/bin/env python3
"""Writes the glTF inputs the load-time measurement of the README uses (the
Khronos sample assets have no mesh near a million triangles):

  grid-1m.glb            one 708 x 708 quad grid (1,002,528 triangles) with
                         normals and texcoords in the BIN chunk
  grid-1m-embedded.gltf  the same grid as one data: URI (37 MB of JSON text)
  nodes-20k.gltf         JSON-heavy: 20,000 nodes, each with its own mesh and
                         three accessors on one small shared buffer (9 MB of
                         JSON, ~900k values)

Usage: scripts/make_load_assets.py OUT_DIR
"""

from __future__ import annotations

import base64
import json
import struct
import sys
from pathlib import Path

N = 708  # quads per side


def grid_bytes() -> tuple[bytes, int, int]:
    verts = N + 1
    pos = bytearray()
    nrm = bytearray()
    uv = bytearray()
    for j in range(verts):
        for i in range(verts):
            pos += struct.pack("<3f", i / N - 0.5, 0.0, j / N - 0.5)
            nrm += struct.pack("<3f", 0.0, 1.0, 0.0)
            uv += struct.pack("<2f", i / N, j / N)
    idx = bytearray()
    for j in range(N):
        for i in range(N):
            a = j * verts + i
            b, c, d = a + 1, a + verts, a + verts + 1
            idx += struct.pack("<6I", a, c, b, b, c, d)
    return bytes(pos) + bytes(nrm) + bytes(uv) + bytes(idx), verts * verts, 6 * N * N


def grid_doc(data_len: int, n_verts: int, n_idx: int) -> dict:
    v3 = 12 * n_verts
    v2 = 8 * n_verts
    return {
        "asset": {"version": "2.0"},
        "extensionsUsed": ["KHR_lights_punctual"],
        "extensions": {"KHR_lights_punctual": {"lights": [{"type": "directional", "intensity": 3.0}]}},
        "scene": 0,
        "scenes": [{"nodes": [0, 1]}],
        "nodes": [{"mesh": 0}, {"extensions": {"KHR_lights_punctual": {"light": 0}},
                                "rotation": [-0.7071068, 0.0, 0.0, 0.7071068]}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}, "indices": 3}]}],
        "buffers": [{"byteLength": data_len}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": v3, "target": 34962},
            {"buffer": 0, "byteOffset": v3, "byteLength": v3, "target": 34962},
            {"buffer": 0, "byteOffset": 2 * v3, "byteLength": v2, "target": 34962},
            {"buffer": 0, "byteOffset": 2 * v3 + v2, "byteLength": 4 * n_idx, "target": 34963},
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": n_verts, "type": "VEC3",
             "min": [-0.5, 0.0, -0.5], "max": [0.5, 0.0, 0.5]},
            {"bufferView": 1, "componentType": 5126, "count": n_verts, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5126, "count": n_verts, "type": "VEC2"},
            {"bufferView": 3, "componentType": 5125, "count": n_idx, "type": "SCALAR"},
        ],
    }


def glb(doc: dict, binary: bytes) -> bytes:
    binary += b"\0" * (-len(binary) % 4)
    text = json.dumps(doc).encode()
    text += b" " * (-len(text) % 4)
    total = 12 + 8 + len(text) + 8 + len(binary)
    return (struct.pack("<4sII", b"glTF", 2, total) + struct.pack("<I4s", len(text), b"JSON") + text +
            struct.pack("<I4s", len(binary), b"BIN\0") + binary)


def many_nodes(count: int) -> dict:
    # One triangle shared by every mesh: the cost is the JSON, not the data.
    data = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0) + struct.pack("<9f", 0, 0, 1, 0, 0, 1, 0, 0, 1) + \
        struct.pack("<3I", 0, 1, 2)
    uri = "data:application/octet-stream;base64," + base64.b64encode(data).decode()
    doc = grid_doc(0, 0, 0)
    doc["buffers"] = [{"byteLength": len(data), "uri": uri}]
    doc["bufferViews"] = [{"buffer": 0, "byteOffset": 0, "byteLength": 36, "byteStride": 12},
                          {"buffer": 0, "byteOffset": 36, "byteLength": 36, "byteStride": 12},
                          {"buffer": 0, "byteOffset": 72, "byteLength": 12}]
    doc["accessors"] = []
    doc["meshes"] = []
    doc["nodes"] = []
    for k in range(count):
        a = len(doc["accessors"])
        doc["accessors"] += [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5125, "count": 3, "type": "SCALAR"},
        ]
        doc["meshes"].append({"name": f"mesh {k}", "primitives": [
            {"attributes": {"POSITION": a, "NORMAL": a + 1}, "indices": a + 2}]})
        doc["nodes"].append({"name": f"node {k}", "mesh": k,
                             "translation": [(k % 141) * 1.5, (k // 141) * 1.5, 0.0]})
    doc["nodes"].append({"extensions": {"KHR_lights_punctual": {"light": 0}}})
    doc["scenes"] = [{"nodes": list(range(count + 1))}]
    return doc



def main() -> None:
    out = Path(sys.argv[1])
    out.mkdir(parents=True, exist_ok=True)
    data, n_verts, n_idx = grid_bytes()
    doc = grid_doc(len(data), n_verts, n_idx)
    (out / "grid-1m.glb").write_bytes(glb(doc, data))
    doc["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64.b64encode(data).decode()
    (out / "grid-1m-embedded.gltf").write_text(json.dumps(doc))
    (out / "nodes-20k.gltf").write_text(json.dumps(many_nodes(20000)))


if __name__ == "__main__":
    main()

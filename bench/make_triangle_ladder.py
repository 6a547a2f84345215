#!/usr/bin/env python3
"""Scenes for the cost model's triangle sweep: the diffuse Cornell box of
scenes/cornell-empty with one white sphere of about N triangles added
(a UV sphere, 2 x rings x segments triangles), written as self-contained
glTF files:

    make_triangle_ladder.py OUT_DIR 1000 10000 100000 1000000

prints the paths written, one per line.
"""
import base64
import json
import math
import struct
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def sphere(triangles, center, radius):
    rings = max(2, int(round(math.sqrt(triangles / 4.0))))
    segments = max(3, int(round(triangles / (2.0 * rings))))
    positions, normals, indices = [], [], []
    for i in range(rings + 1):
        theta = math.pi * i / rings
        for j in range(segments + 1):
            phi = 2.0 * math.pi * j / segments
            n = (math.sin(theta) * math.cos(phi), math.cos(theta), math.sin(theta) * math.sin(phi))
            normals.append(n)
            positions.append(tuple(c + radius * a for c, a in zip(center, n)))
    row = segments + 1
    for i in range(rings):
        for j in range(segments):
            a, b = i * row + j, i * row + j + 1
            c, d = (i + 1) * row + j, (i + 1) * row + j + 1
            if i > 0:
                indices += [a, b, c]
            if i < rings - 1:
                indices += [b, d, c]
    return positions, normals, indices


def add_sphere(doc, triangles):
    positions, normals, indices = sphere(triangles, (0.0, -0.5, 0.0), 0.45)
    pos = b"".join(struct.pack("<3f", *p) for p in positions)
    nor = b"".join(struct.pack("<3f", *n) for n in normals)
    idx = b"".join(struct.pack("<I", i) for i in indices)
    blob = pos + nor + idx
    buffer = len(doc["buffers"])
    doc["buffers"].append({"byteLength": len(blob),
                           "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode()})
    views = len(doc["bufferViews"])
    doc["bufferViews"] += [
        {"buffer": buffer, "byteOffset": 0, "byteLength": len(pos), "target": 34962},
        {"buffer": buffer, "byteOffset": len(pos), "byteLength": len(nor), "target": 34962},
        {"buffer": buffer, "byteOffset": len(pos) + len(nor), "byteLength": len(idx), "target": 34963},
    ]
    acc = len(doc["accessors"])
    lo = [min(p[k] for p in positions) for k in range(3)]
    hi = [max(p[k] for p in positions) for k in range(3)]
    doc["accessors"] += [
        {"bufferView": views, "componentType": 5126, "count": len(positions), "type": "VEC3", "min": lo, "max": hi},
        {"bufferView": views + 1, "componentType": 5126, "count": len(normals), "type": "VEC3"},
        {"bufferView": views + 2, "componentType": 5125, "count": len(indices), "type": "SCALAR"},
    ]
    material = 0  # the box's white
    mesh = len(doc["meshes"])
    doc["meshes"].append({"name": "sphere", "primitives": [
        {"attributes": {"POSITION": acc, "NORMAL": acc + 1}, "indices": acc + 2, "material": material}]})
    node = len(doc["nodes"])
    doc["nodes"].append({"name": "sphere", "mesh": mesh})
    doc["scenes"][doc.get("scene", 0)]["nodes"].append(node)
    return len(indices) // 3


def main():
    out = Path(sys.argv[1])
    out.mkdir(parents=True, exist_ok=True)
    for n in [int(float(a)) for a in sys.argv[2:]]:
        doc = json.loads((ROOT / "scenes/cornell-empty/cornell-empty.gltf").read_text())
        made = add_sphere(doc, n)
        path = out / f"cornell-sphere-{n}.gltf"
        path.write_text(json.dumps(doc))
        print(path, made, file=sys.stderr)
        print(path)


if __name__ == "__main__":
    main()

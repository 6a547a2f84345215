#!/usr/bin/env python3
"""Writes scenes/spot-glossy/spot-glossy.gltf: a white room lit by a spot light
and a dim point light (no area light), with a glossy metal sphere (GGX,
roughness 0.35), a diffuse block and a thin glass pane - a second benchmark
scene whose light types and materials differ from the Cornell box's."""
import base64
import json
import math
import struct
import sys
from pathlib import Path


class Doc:
    def __init__(self):
        self.bin = bytearray()
        self.g = {"asset": {"version": "2.0", "generator": "photonmap scripts/make_spot_glossy.py",
                            "extras": {"conventions": "as scenes/README.md (metres, Y up, W/sr, linear sRGB)"}},
                  "scene": 0, "scenes": [{"nodes": []}], "nodes": [], "meshes": [], "materials": [],
                  "accessors": [], "bufferViews": [], "cameras": [],
                  "extensionsUsed": ["KHR_lights_punctual", "KHR_materials_specular", "KHR_materials_transmission",
                                     "KHR_materials_ior"],
                  "extensions": {"KHR_lights_punctual": {"lights": []}}}

    def view(self, data):
        while len(self.bin) % 4:
            self.bin.append(0)
        off = len(self.bin)
        self.bin += data
        self.g["bufferViews"].append({"buffer": 0, "byteOffset": off, "byteLength": len(data)})
        return len(self.g["bufferViews"]) - 1

    def accessor(self, values, typ, comp):
        fmt = "f" if comp == 5126 else "I"
        flat = [c for v in values for c in (v if isinstance(v, (list, tuple)) else [v])]
        acc = {"bufferView": self.view(struct.pack("<%d%s" % (len(flat), fmt), *flat)), "componentType": comp,
               "count": len(values), "type": typ}
        if typ == "VEC3" and comp == 5126:
            acc["min"] = [min(v[i] for v in values) for i in range(3)]
            acc["max"] = [max(v[i] for v in values) for i in range(3)]
        self.g["accessors"].append(acc)
        return len(self.g["accessors"]) - 1

    def material(self, m):
        self.g["materials"].append(m)
        return len(self.g["materials"]) - 1

    def node(self, n):
        self.g["nodes"].append(n)
        self.g["scenes"][0]["nodes"].append(len(self.g["nodes"]) - 1)

    def mesh(self, name, pos, nrm, idx, mat, **node):
        p = {"attributes": {"POSITION": self.accessor(pos, "VEC3", 5126), "NORMAL": self.accessor(nrm, "VEC3", 5126)},
             "indices": self.accessor(idx, "SCALAR", 5125), "material": mat}
        self.g["meshes"].append({"name": name, "primitives": [p]})
        self.node({"name": name, "mesh": len(self.g["meshes"]) - 1, **node})

    def light(self, light, **node):
        self.g["extensions"]["KHR_lights_punctual"]["lights"].append(light)
        self.node({**node, "extensions": {"KHR_lights_punctual": {
            "light": len(self.g["extensions"]["KHR_lights_punctual"]["lights"]) - 1}}})

    def write(self, path):
        self.g["buffers"] = [{"byteLength": len(self.bin),
                              "uri": "data:application/octet-stream;base64," + base64.b64encode(self.bin).decode()}]
        Path(path).write_text(json.dumps(self.g, indent=1))


def lambert(color):
    return {"pbrMetallicRoughness": {"baseColorFactor": color + [1.0], "metallicFactor": 0.0, "roughnessFactor": 1.0},
            "doubleSided": True, "extensions": {"KHR_materials_specular": {"specularFactor": 0.0}}}


def quad(d, name, a, b, c, e, mat):
    n = [float(x) for x in cross(sub(b, a), sub(c, a))]
    ln = math.sqrt(sum(x * x for x in n))
    n = [x / ln for x in n]
    d.mesh(name, [a, b, c, e], [n] * 4, [0, 1, 2, 0, 2, 3], mat)


def sub(a, b):
    return [a[i] - b[i] for i in range(3)]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def box(d, name, lo, hi, mat):
    x0, y0, z0 = lo
    x1, y1, z1 = hi
    faces = [([x0, y0, z1], [x1, y0, z1], [x1, y1, z1], [x0, y1, z1]), ([x1, y0, z0], [x0, y0, z0], [x0, y1, z0], [x1, y1, z0]),
             ([x0, y0, z0], [x0, y0, z1], [x0, y1, z1], [x0, y1, z0]), ([x1, y0, z1], [x1, y0, z0], [x1, y1, z0], [x1, y1, z1]),
             ([x0, y1, z1], [x1, y1, z1], [x1, y1, z0], [x0, y1, z0]), ([x0, y0, z0], [x1, y0, z0], [x1, y0, z1], [x0, y0, z1])]
    for i, f in enumerate(faces):
        quad(d, f"{name}_{i}", *f, mat)


def sphere(d, name, mat, center, radius, seg=64):
    pos, nrm, idx = [], [], []
    rings = seg // 2
    for r in range(rings + 1):
        for s in range(seg + 1):
            th, ph = math.pi * r / rings, 2 * math.pi * s / seg
            n = [math.sin(th) * math.cos(ph), math.cos(th), math.sin(th) * math.sin(ph)]
            nrm.append(n)
            pos.append([center[i] + radius * n[i] for i in range(3)])
    # Ring r + 1 lies below ring r and the angle ph turns from +X towards +Z, so
    # (a, a + 1, c) is counter-clockwise seen from outside, the side NORMAL points
    # to (glTF's front; the loader would otherwise turn each one with a warning).
    # The rings at the poles are one point: their zero-area half of the quad is
    # left out instead of being written for the loader to drop.
    for r in range(rings):
        for s in range(seg):
            a = r * (seg + 1) + s
            c = a + seg + 1
            if r > 0:
                idx += [a, a + 1, c]
            if r < rings - 1:
                idx += [a + 1, c + 1, c]
    d.mesh(name, pos, nrm, idx, mat)


def main(out):
    d = Doc()
    white = d.material({**lambert([0.75, 0.75, 0.72]), "name": "white"})
    blue = d.material({**lambert([0.15, 0.25, 0.6]), "name": "blue"})
    gold = d.material({"name": "glossy gold", "pbrMetallicRoughness": {"baseColorFactor": [0.95, 0.7, 0.35, 1.0],
                                                                       "metallicFactor": 1.0, "roughnessFactor": 0.35}})
    pane = d.material({"name": "thin glass", "pbrMetallicRoughness": {"baseColorFactor": [1, 1, 1, 1],
                                                                      "metallicFactor": 0.0, "roughnessFactor": 0.0},
                       "doubleSided": True,
                       "extensions": {"KHR_materials_transmission": {"transmissionFactor": 1.0},
                                      "KHR_materials_ior": {"ior": 1.5}}})
    # Room: floor, ceiling, back, left, right (inward-facing, double-sided white; left wall blue)
    quad(d, "floor", [-1, -1, 1], [1, -1, 1], [1, -1, -1], [-1, -1, -1], white)
    quad(d, "ceiling", [-1, 1, -1], [1, 1, -1], [1, 1, 1], [-1, 1, 1], white)
    quad(d, "back", [-1, -1, -1], [1, -1, -1], [1, 1, -1], [-1, 1, -1], white)
    quad(d, "left", [-1, -1, 1], [-1, -1, -1], [-1, 1, -1], [-1, 1, 1], blue)
    quad(d, "right", [1, -1, -1], [1, -1, 1], [1, 1, 1], [1, 1, -1], white)
    sphere(d, "gold_sphere", gold, [-0.35, -0.6, -0.2], 0.4)
    box(d, "block", [0.2, -1.0, -0.6], [0.7, -0.3, -0.1], white)
    quad(d, "pane", [0.05, -1.0, 0.45], [0.75, -1.0, 0.25], [0.75, -0.2, 0.25], [0.05, -0.2, 0.45], pane)
    # Spot light near the ceiling, tilted towards the sphere; a dim point light fills the room.
    tilt = math.radians(60)  # rotate -Z (forward) down towards -Y, about +X
    d.light({"name": "spot", "type": "spot", "color": [1.0, 0.92, 0.8], "intensity": 6.0,
             "spot": {"innerConeAngle": 0.35, "outerConeAngle": 0.6}},
            translation=[0.1, 0.9, 0.6], rotation=[-math.sin(tilt / 2), 0, 0, math.cos(tilt / 2)])
    d.light({"name": "fill", "type": "point", "color": [0.8, 0.85, 1.0], "intensity": 0.4},
            translation=[0.6, 0.7, 0.7])
    d.g["cameras"].append({"name": "camera", "type": "perspective",
                           "perspective": {"yfov": 0.6860487863861751, "aspectRatio": 1.0, "znear": 0.01}})
    d.node({"name": "camera", "camera": 0, "translation": [0.0, 0.0, 3.9]})
    d.write(out)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "scenes/spot-glossy/spot-glossy.gltf")

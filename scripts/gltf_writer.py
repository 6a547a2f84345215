"""The glTF writer of the generated scenes (scripts/make_*.py): a document
with one embedded base64 buffer, materials, meshes of quads, boxes and UV
spheres, punctual lights."""
import base64
import json
import math
import struct
from pathlib import Path


class Doc:
    """A glTF 2.0 document with one embedded buffer; `generator` names the script."""

    def __init__(self, generator):
        self.bin = bytearray()
        self.g = {"asset": {"version": "2.0", "generator": "photonmap " + generator,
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

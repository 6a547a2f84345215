"""What the CLI prints: the usage text, the --set field list, --quiet with a
camera path, and `info`'s warnings and materials on generated glTF files."""

from __future__ import annotations

import base64
import json
import re
import struct
from pathlib import Path

from conftest import CORNELL, TINY


def test_usage_names_the_info_options_not_a_lights_argument(run):
    r = run("--help")
    assert r.returncode == 0, r.stderr
    assert "info SCENE [options]" in r.stdout and "[lights]" not in r.stdout, r.stdout
    assert "photonmap info --help" in r.stdout


def test_set_lists_each_field_once(run):
    text = " ".join(run("render", "--help").stdout.split())
    fields = re.search(r"--set KEY=VALUE .*?\(fields: ([^)]*)\)", text).group(1).split(", ")
    assert "seed" in fields and "caustic_radius" in fields and "global_photons" in fields, fields
    assert len(fields) == len(set(fields)), sorted(f for f in fields if fields.count(f) > 1)


def test_quiet_path_prints_nothing(run, tmp_path):
    keys = tmp_path / "keys.json"
    keys.write_text(json.dumps({"poses": [{"eye": [0, 0, 3.9], "target": [0, 0, 0]},
                                          {"eye": [0.2, 0, 3.9], "target": [0, 0, 0]}]}))
    r = run("render", CORNELL, "--path", keys, "--out", tmp_path / "p.exr", "--quiet", *TINY)
    assert r.returncode == 0, r.stderr
    assert r.stdout == "" and r.stderr == ""
    assert sorted(p.name for p in tmp_path.glob("p_*.exr")) == ["p_0000.exr", "p_0001.exr"]
    # Without --quiet: a line per frame.
    r = run("render", CORNELL, "--path", keys, "--out", tmp_path / "q.exr", *TINY)
    assert r.returncode == 0 and len(re.findall(r"^frame \d/2 ", r.stdout, re.M)) == 2, r.stdout


def quads_gltf(path: Path, primitives: int, *, material_for=lambda i: 0, materials: int = 1) -> Path:
    """`primitives` meshes on their own nodes, each a unit quad plus two
    zero-area triangles; a point light above them."""
    pos = [(-0.5, 0, -0.5), (0.5, 0, -0.5), (0.5, 0, 0.5), (-0.5, 0, 0.5)]
    idx = [0, 2, 1, 0, 3, 2, 0, 0, 1, 2, 2, 2]  # the last two triangles have no area
    pos_bytes = b"".join(struct.pack("<3f", *p) for p in pos)
    idx_bytes = struct.pack(f"<{len(idx)}H", *idx)
    data = pos_bytes + idx_bytes
    doc = {
        "asset": {"version": "2.0"},
        "buffers": [{"byteLength": len(data),
                     "uri": "data:application/octet-stream;base64," + base64.b64encode(data).decode()}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": len(pos_bytes)},
                        {"buffer": 0, "byteOffset": len(pos_bytes), "byteLength": len(idx_bytes)}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
                       "min": [-0.5, 0, -0.5], "max": [0.5, 0, 0.5]},
                      {"bufferView": 1, "componentType": 5123, "count": len(idx), "type": "SCALAR"}],
        "materials": [{"name": f"grey {m}", "pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.5, 0.5, 1],
                                                                       "metallicFactor": 0}}
                      for m in range(materials)],
        "meshes": [], "nodes": [],
        "extensionsUsed": ["KHR_lights_punctual"],
        "extensions": {"KHR_lights_punctual": {"lights": [{"type": "point", "intensity": 10}]}},
    }
    for i in range(primitives):
        prim = {"attributes": {"POSITION": 0}, "indices": 1}
        if material_for(i) is not None:
            prim["material"] = material_for(i)
        doc["meshes"].append({"primitives": [prim]})
        doc["nodes"].append({"mesh": i, "translation": [1.5 * i, 0, 0]})
    doc["nodes"].append({"translation": [0, 2, 0], "extensions": {"KHR_lights_punctual": {"light": 0}}})
    doc["scenes"] = [{"nodes": list(range(len(doc["nodes"])))}]
    doc["scene"] = 0
    path.write_text(json.dumps(doc))
    return path


def test_info_aggregates_degenerate_triangle_warnings(run, tmp_path):
    r = run("info", quads_gltf(tmp_path / "many.gltf", 30))
    assert r.returncode == 0, r.stderr
    lines = [ln for ln in r.stderr.splitlines() if "degenerate" in ln]
    assert len(lines) == 1, lines
    assert "60 degenerate triangle(s) dropped in 30 primitive instances" in lines[0], lines
    assert "and 26 more primitives" in lines[0], lines
    # One primitive: the warning names it as before.
    r = run("info", quads_gltf(tmp_path / "one.gltf", 1))
    assert [ln for ln in r.stderr.splitlines() if "degenerate" in ln] == \
        ["warning: mesh 0 primitive 0: 2 degenerate triangle(s) dropped"]


def test_info_lists_the_default_material_only_when_a_primitive_uses_it(run, tmp_path):
    r = run("info", quads_gltf(tmp_path / "own.gltf", 2, materials=2, material_for=lambda i: i))
    assert r.returncode == 0, r.stderr
    assert "glTF default" not in r.stderr
    assert re.search(r"\b2 materials\b", r.stderr), r.stderr
    r = run("info", quads_gltf(tmp_path / "mixed.gltf", 2, material_for=lambda i: None if i else 0))
    assert r.returncode == 0, r.stderr
    assert "glTF default" in r.stderr and re.search(r"\b2 materials\b", r.stderr), r.stderr
    # The Cornell box gives every primitive a material.
    assert "glTF default" not in run("info", CORNELL).stderr

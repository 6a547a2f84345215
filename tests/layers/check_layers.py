#!/usr/bin/python3
"""Checks that libphotonmap/src's folders only include from the layers below them.

Every `#include "..."` under the source tree is resolved to the folder it
names. A file may include files of its own folder and of any folder lower in
LAYERS; an include of a folder higher up (or of the same height: the order is
total), of a folder LAYERS does not name, or one that cannot be found, fails.
Public headers are included as <photonmap/...> and are not checked.

    check_layers.py [--src DIR]   # default: libphotonmap/src beside this test

Exit status 0 when every include looks down, 1 with one line per offending
include otherwise.
"""
from __future__ import annotations

import argparse
import pathlib
import re
import sys

# Bottom to top. Keep in step with the table in README.md ("Where things are").
LAYERS = [
    "core",      # names of the public enums, JSON limits, thread arenas, progress
    "settings",  # quality presets, settings JSON, range checks
    "camera",    # camera paths
    "sampling",  # random streams, warps, distributions
    "image",     # HDR images, EXR and PNG, metrics
    "geometry",  # rays, triangle meshes, the BVH (no materials: hit filters come from above)
    "shading",   # BSDF and texture maths on resolved parameters (no scene)
    "scene",     # the data model, materials and lights, what a hit reads from the scene
    "gltf",      # glTF to the data model, and Scene::load
    "photons",   # photon tracing, stores, kd-trees, the maps' record caches
    "render",    # the integrator and frames
    "cost",      # the cost model, with its pilot runs of the passes below it
]

INCLUDE = re.compile(r'^\s*#\s*include\s*"([^"]+)"')


def folder_of(path: pathlib.Path, src: pathlib.Path) -> str | None:
    """The first folder under src that `path` lies in, or None outside src or at its top."""
    try:
        parts = path.relative_to(src).parts
    except ValueError:
        return None
    return parts[0] if len(parts) > 1 else None


def check(src: pathlib.Path) -> list[str]:
    rank = {name: i for i, name in enumerate(LAYERS)}
    problems = []
    for file in sorted(p for p in src.rglob("*") if p.suffix in {".hpp", ".cpp", ".h", ".inl"}):
        where = file.relative_to(src)
        own = folder_of(file, src)
        if own not in rank:
            problems.append(f"{where}: folder '{own or '.'}' is not in the layer table")
            continue
        for number, line in enumerate(file.read_text(encoding="utf-8").splitlines(), 1):
            match = INCLUDE.match(line)
            if not match:
                continue
            name = match.group(1)
            # As the compiler looks: beside the including file first, then the
            # source root (the tests' include path).
            target = next((c.resolve() for c in (file.parent / name, src / name) if c.exists()), None)
            if target is None:
                problems.append(f"{where}:{number}: \"{name}\" not found beside the file or under src/")
                continue
            other = folder_of(target, src)
            if other is None:
                problems.append(f"{where}:{number}: \"{name}\" lies outside src/'s folders")
            elif other not in rank:
                problems.append(f"{where}:{number}: \"{name}\" is in '{other}', which is not in the layer table")
            elif rank[other] > rank[own]:
                problems.append(f"{where}:{number}: {own} includes {other} (\"{name}\"), a layer above it")
    return problems


def main() -> int:
    here = pathlib.Path(__file__).resolve().parent
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--src", type=pathlib.Path, default=here.parent.parent / "libphotonmap" / "src")
    args = parser.parse_args()
    src = args.src.resolve()
    if not src.is_dir():
        print(f"{src}: not a folder", file=sys.stderr)
        return 1
    problems = check(src)
    for p in problems:
        print(p, file=sys.stderr)
    if problems:
        print(f"{len(problems)} include(s) against the layer order: {' < '.join(LAYERS)}", file=sys.stderr)
        return 1
    print(f"every include looks down: {' < '.join(LAYERS)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

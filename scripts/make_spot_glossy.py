#!/usr/bin/env python3
"""Writes scenes/spot-glossy/spot-glossy.gltf: a white room lit by a spot light
and a dim point light (no area light), with a glossy metal sphere (GGX,
roughness 0.35), a diffuse block and a thin glass pane - a second benchmark
scene whose light types and materials differ from the Cornell box's."""
import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import cornell_box  # noqa: E402
from gltf_writer import Doc, box, lambert, quad, sphere  # noqa: E402


def main(out):
    d = Doc("scripts/make_spot_glossy.py")
    white = d.material({**lambert([0.75, 0.75, 0.72]), "name": "white"})
    blue = d.material({**lambert([0.15, 0.25, 0.6]), "name": "blue"})
    gold = d.material({"name": "glossy gold", "pbrMetallicRoughness": {"baseColorFactor": [0.95, 0.7, 0.35, 1.0],
                                                                       "metallicFactor": 1.0, "roughnessFactor": 0.35}})
    pane = d.material({"name": "thin glass", "pbrMetallicRoughness": {"baseColorFactor": [1, 1, 1, 1],
                                                                      "metallicFactor": 0.0, "roughnessFactor": 0.0},
                       "doubleSided": True,
                       "extensions": {"KHR_materials_transmission": {"transmissionFactor": 1.0},
                                      "KHR_materials_ior": {"ior": 1.5}}})
    cornell_box.walls(d, white, blue, white)  # inward-facing, the left wall blue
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
    cornell_box.camera(d)
    d.write(out)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "scenes/spot-glossy/spot-glossy.gltf")

#!/usr/bin/env python3
"""Writes scenes/cornell-submerged/cornell-submerged.gltf: the Cornell box of
cornell-glass (same walls, colours, area light and camera) holding a clear
solid glass ball (IOR 1.5, smooth, white, KHR_materials_transmission +
_ior + _volume) with a matte Lambert core inside it, and the same matte
sphere in the open beside it.

Everything that lights the core, and everything the camera sees of it,
crosses the glass: the radiance at the core is the radiance inside a medium
of IOR 1.5 (2.25 x the outside radiance along a ray through the glass), and
the camera sees it divided by 2.25 again. The open sphere is the control:
same material, same size, no glass.

The core is concentric with the ball and its radius is 0.55 of the ball's,
below 1/1.5: every ray leaving the core meets the ball's surface at less
than the critical angle, so no light is trapped by total internal reflection
and the paths stay short (the reference does not depend on the peers'
bounce limits). The ball and the open sphere float 2 mm above the floor.
The glass is white and smooth, which both peer translations render as glTF
does (shared/peers/cycles/README.md, scripts/mitsuba_scene.py)."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import cornell_box  # noqa: E402
from cornell_box import GREEN, RED, WHITE  # noqa: E402
from gltf_writer import Doc, lambert, sphere  # noqa: E402

MATTE = [0.8, 0.65, 0.3]
BALL_CENTRE, BALL_RADIUS = [0.4, -0.598, 0.1], 0.4
CORE_RADIUS = 0.22
OPEN_CENTRE = [-0.45, -0.778, -0.3]


def main(out):
    d = Doc("scripts/make_cornell_submerged.py")
    d.g["extensionsUsed"] = ["KHR_materials_specular", "KHR_materials_emissive_strength",
                             "KHR_materials_transmission", "KHR_materials_ior", "KHR_materials_volume"]
    del d.g["extensions"]  # no punctual lights
    d.g["asset"]["extras"]["name"] = "cornell-submerged"
    white = d.material({**lambert(WHITE), "name": "white"})
    red = d.material({**lambert(RED), "name": "red"})
    green = d.material({**lambert(GREEN), "name": "green"})
    matte = d.material({**lambert(MATTE), "name": "matte"})
    light = d.material(cornell_box.LIGHT)
    glass = d.material({"name": "clear glass", "pbrMetallicRoughness": {"baseColorFactor": [1, 1, 1, 1],
                                                                        "metallicFactor": 0.0, "roughnessFactor": 0.0},
                        "extensions": {"KHR_materials_transmission": {"transmissionFactor": 1.0},
                                       "KHR_materials_ior": {"ior": 1.5},
                                       "KHR_materials_volume": {"thicknessFactor": 2 * BALL_RADIUS}}})
    cornell_box.walls(d, white, red, green)
    cornell_box.area_light(d, light)
    sphere(d, "glass_ball", glass, BALL_CENTRE, BALL_RADIUS, seg=128)
    sphere(d, "submerged_core", matte, BALL_CENTRE, CORE_RADIUS, seg=96)
    sphere(d, "open_sphere", matte, OPEN_CENTRE, CORE_RADIUS, seg=96)
    cornell_box.camera(d)
    Path(out).parent.mkdir(parents=True, exist_ok=True)
    d.write(out)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "scenes/cornell-submerged/cornell-submerged.gltf")

#!/usr/bin/env python3
"""Writes scenes/cornell-plastic/cornell-plastic.gltf: the Cornell box (the
geometry, colours, area light and camera of cornell-glossy) whose five walls
are *default* glTF dielectrics - metallic 0, roughness 0.5, no extensions, so
specularFactor 1 and ior 1.5: a Lambert base under a GGX layer mixed by
Schlick Fresnel (glTF 2.0 Appendix B, fresnel_mix) - with a rough copper
sphere (glTF conductor, roughness 0.25), a pure Lambert sphere
(specularFactor 0) and a point light beside the area light.

Its reference is rendered by Mitsuba 3 from this same file
(scripts/mitsuba_render.py); scenes/cornell-plastic/README.md says which
regions are comparable (the conductor and Lambert materials match Mitsuba's
exactly, the plastic walls do not)."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import cornell_box  # noqa: E402
from cornell_box import GREEN, RED, WHITE  # noqa: E402
from gltf_writer import Doc, lambert, sphere  # noqa: E402



def plastic(name, color):
    # Nothing but the core material: every other parameter takes glTF's default.
    return {"name": name, "pbrMetallicRoughness": {"baseColorFactor": color + [1.0], "metallicFactor": 0.0,
                                                   "roughnessFactor": 0.5}, "doubleSided": True}


def main(out):
    d = Doc("scripts/make_cornell_plastic.py")
    d.g["extensionsUsed"] = ["KHR_lights_punctual", "KHR_materials_specular", "KHR_materials_emissive_strength"]
    d.g["asset"]["extras"]["name"] = "cornell-plastic"
    white = d.material(plastic("white plastic", WHITE))
    red = d.material(plastic("red plastic", RED))
    green = d.material(plastic("green plastic", GREEN))
    light = d.material(cornell_box.LIGHT)
    copper = d.material({"name": "rough copper", "pbrMetallicRoughness": {
        "baseColorFactor": [0.955, 0.638, 0.538, 1.0], "metallicFactor": 1.0, "roughnessFactor": 0.25}})
    matte = d.material({**lambert([0.8, 0.8, 0.8]), "name": "matte white"})
    cornell_box.walls(d, white, red, green)
    cornell_box.area_light(d, light)
    sphere(d, "copper_sphere", copper, [-0.42, -0.618, -0.35], 0.38)
    sphere(d, "matte_sphere", matte, [0.42, -0.648, 0.3], 0.35)
    d.light({"name": "bulb", "type": "point", "color": [1.0, 0.95, 0.85], "intensity": 1.2},
            translation=[0.1, 0.55, 0.6])
    cornell_box.camera(d)
    Path(out).parent.mkdir(parents=True, exist_ok=True)
    d.write(out)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "scenes/cornell-plastic/cornell-plastic.gltf")

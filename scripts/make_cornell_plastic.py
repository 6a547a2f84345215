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
from make_spot_glossy import Doc, lambert, quad, sphere  # noqa: E402

WHITE = [0.885809, 0.698859, 0.666422]
RED = [0.570068, 0.0430135, 0.0443706]
GREEN = [0.105421, 0.37798, 0.076425]


def plastic(name, color):
    # Nothing but the core material: every other parameter takes glTF's default.
    return {"name": name, "pbrMetallicRoughness": {"baseColorFactor": color + [1.0], "metallicFactor": 0.0,
                                                   "roughnessFactor": 0.5}, "doubleSided": True}


def main(out):
    d = Doc()
    d.g["extensionsUsed"] = ["KHR_lights_punctual", "KHR_materials_specular", "KHR_materials_emissive_strength"]
    d.g["asset"]["generator"] = "photonmap scripts/make_cornell_plastic.py"
    d.g["asset"]["extras"]["name"] = "cornell-plastic"
    white = d.material(plastic("white plastic", WHITE))
    red = d.material(plastic("red plastic", RED))
    green = d.material(plastic("green plastic", GREEN))
    light = d.material({"name": "light", "pbrMetallicRoughness": {"baseColorFactor": [0, 0, 0, 1],
                                                                  "metallicFactor": 0.0, "roughnessFactor": 1.0},
                        "emissiveFactor": [1.0, 0.7607168107902321, 0.36730135421765375], "doubleSided": False,
                        "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 18.387},
                                       "KHR_materials_specular": {"specularFactor": 0.0}}})
    copper = d.material({"name": "rough copper", "pbrMetallicRoughness": {
        "baseColorFactor": [0.955, 0.638, 0.538, 1.0], "metallicFactor": 1.0, "roughnessFactor": 0.25}})
    matte = d.material({**lambert([0.8, 0.8, 0.8]), "name": "matte white"})
    # Inward-facing box, open at z = +1 (CCW seen from inside).
    quad(d, "floor", [-1, -1, 1], [1, -1, 1], [1, -1, -1], [-1, -1, -1], white)
    quad(d, "ceiling", [-1, 1, -1], [1, 1, -1], [1, 1, 1], [-1, 1, 1], white)
    quad(d, "back", [-1, -1, -1], [1, -1, -1], [1, 1, -1], [-1, 1, -1], white)
    quad(d, "left", [-1, -1, 1], [-1, -1, -1], [-1, 1, -1], [-1, 1, 1], red)
    quad(d, "right", [1, -1, -1], [1, -1, 1], [1, 1, 1], [1, 1, -1], green)
    # The area light faces down (its front is -Y), 1 cm under the ceiling.
    y = 0.99
    quad(d, "light", [-0.25, y, -0.25], [0.25, y, -0.25], [0.25, y, 0.25], [-0.25, y, 0.25], light)
    sphere(d, "copper_sphere", copper, [-0.42, -0.618, -0.35], 0.38)
    sphere(d, "matte_sphere", matte, [0.42, -0.648, 0.3], 0.35)
    d.light({"name": "bulb", "type": "point", "color": [1.0, 0.95, 0.85], "intensity": 1.2},
            translation=[0.1, 0.55, 0.6])
    d.g["cameras"].append({"name": "camera", "type": "perspective",
                           "perspective": {"yfov": 0.6860487863861751, "aspectRatio": 1.0, "znear": 0.01}})
    d.node({"name": "camera", "camera": 0, "translation": [0.0, 0.0, 3.9]})
    Path(out).parent.mkdir(parents=True, exist_ok=True)
    d.write(out)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "scenes/cornell-plastic/cornell-plastic.gltf")

"""The Cornell box the generated scenes share (cornell-glass's and
cornell-glossy's geometry): five inward-facing walls, the area light 1 cm
under the ceiling, the camera, and the wall colours."""
from gltf_writer import quad

WHITE = [0.885809, 0.698859, 0.666422]
RED = [0.570068, 0.0430135, 0.0443706]
GREEN = [0.105421, 0.37798, 0.076425]

LIGHT = {"name": "light", "pbrMetallicRoughness": {"baseColorFactor": [0, 0, 0, 1],
                                                   "metallicFactor": 0.0, "roughnessFactor": 1.0},
         "emissiveFactor": [1.0, 0.7607168107902321, 0.36730135421765375], "doubleSided": False,
         "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 18.387},
                        "KHR_materials_specular": {"specularFactor": 0.0}}}


def walls(d, white, left, right):
    """The box, open at z = +1 (CCW seen from inside)."""
    quad(d, "floor", [-1, -1, 1], [1, -1, 1], [1, -1, -1], [-1, -1, -1], white)
    quad(d, "ceiling", [-1, 1, -1], [1, 1, -1], [1, 1, 1], [-1, 1, 1], white)
    quad(d, "back", [-1, -1, -1], [1, -1, -1], [1, 1, -1], [-1, 1, -1], white)
    quad(d, "left", [-1, -1, 1], [-1, -1, -1], [-1, 1, -1], [-1, 1, 1], left)
    quad(d, "right", [1, -1, -1], [1, -1, 1], [1, 1, 1], [1, 1, -1], right)


def area_light(d, light):
    """The emissive quad facing down (its front is -Y), 1 cm under the ceiling."""
    y = 0.99
    quad(d, "light", [-0.25, y, -0.25], [0.25, y, -0.25], [0.25, y, 0.25], [-0.25, y, 0.25], light)


def camera(d):
    d.g["cameras"].append({"name": "camera", "type": "perspective",
                           "perspective": {"yfov": 0.6860487863861751, "aspectRatio": 1.0, "znear": 0.01}})
    d.node({"name": "camera", "camera": 0, "translation": [0.0, 0.0, 3.9]})

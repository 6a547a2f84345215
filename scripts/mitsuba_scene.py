#!/usr/bin/env python3
"""Builds a Mitsuba 3 scene (a dict for mi.load_dict) from one of our glTF
files: the same triangles, normals, cameras and lights, read from the file
itself, so the reference renderer sees exactly the geometry photonmap sees.

Only what our reference scenes use is mapped; anything else is refused
(ValueError naming the element) rather than approximated silently:
  - emissive triangles: one-sided `area` emitter, radiance = emissiveFactor x
    KHR_materials_emissive_strength (our conventions)
  - metallic 1, roughness 0, baseColor 1: perfect mirror (`conductor`, no Fresnel)
  - metallic 1 otherwise: `principled` with metallic 1 = glTF's conductor
    (GGX, alpha = roughness^2, Schlick F0 = baseColor)
  - metallic 0, specularFactor 0: `diffuse` (Lambert)
  - transmission 1 (+ volume): smooth solid `dielectric`, exterior IOR 1
  - metallic 0 with a specular layer (a default glTF dielectric): Mitsuba has
    no fresnel_mix; `dielectric_model` picks `principled` (Disney diffuse with
    retro-reflection + GGX with dielectric Fresnel) or `roughplastic` (Lambert
    under a rough dielectric coating with internal reflections, (1-F_i)(1-F_o)
    shape). Neither equals
    glTF's model, so the base colour handed to Mitsuba is calibrated per
    channel so that Mitsuba's white-sky albedo (directional albedo averaged
    over cosine-weighted view directions: what interreflection sees) equals
    glTF's, by numerical quadrature of the glTF formulas and of Mitsuba's
    own BSDF.eval. The angular shapes still differ: see
    scenes/cornell-plastic/README.md for which regions that leaves comparable.
  - KHR_lights_punctual point and directional lights (spot: refused, Mitsuba's
    falloff is not glTF's smooth step).
"""
import base64
import functools
import json
import math
import struct
import tempfile
from pathlib import Path

import numpy as np

COMPONENT = {5126: ("f", 4), 5125: ("I", 4), 5123: ("H", 2), 5121: ("B", 1)}
WIDTH = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}


def _buffers(doc, base):
    out = []
    for b in doc["buffers"]:
        uri = b["uri"]
        out.append(base64.b64decode(uri.split(",", 1)[1]) if uri.startswith("data:")
                   else (base / uri).read_bytes())
    return out


def _accessor(doc, bufs, i):
    a = doc["accessors"][i]
    bv = doc["bufferViews"][a["bufferView"]]
    fmt, size = COMPONENT[a["componentType"]]
    n, w = a["count"], WIDTH[a["type"]]
    stride = bv.get("byteStride", size * w)
    start = bv.get("byteOffset", 0) + a.get("byteOffset", 0)
    data = bufs[bv["buffer"]]
    rows = [struct.unpack_from("<%d%s" % (w, fmt), data, start + k * stride) for k in range(n)]
    return np.array(rows, dtype=np.float64 if fmt == "f" else np.int64)


def _quat_matrix(q):
    x, y, z, w = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def _local(node):
    if "matrix" in node:
        return np.array(node["matrix"], dtype=float).reshape(4, 4).T  # glTF is column-major
    m = np.eye(4)
    m[:3, :3] = _quat_matrix(node.get("rotation", [0, 0, 0, 1])) @ np.diag(node.get("scale", [1, 1, 1]))
    m[:3, 3] = node.get("translation", [0, 0, 0])
    return m


def _walk(doc):
    """(node index, world matrix) for every node reachable from the scene."""
    stack = [(i, np.eye(4)) for i in doc["scenes"][doc.get("scene", 0)]["nodes"]]
    while stack:
        i, parent = stack.pop()
        world = parent @ _local(doc["nodes"][i])
        yield i, world
        stack += [(c, world) for c in doc["nodes"][i].get("children", [])]


def _write_ply(path, pos, nrm, tri):
    with open(path, "wb") as f:
        f.write(("ply\nformat binary_little_endian 1.0\nelement vertex %d\n"
                 "property float x\nproperty float y\nproperty float z\n"
                 "property float nx\nproperty float ny\nproperty float nz\n"
                 "element face %d\nproperty list uchar int vertex_indices\nend_header\n"
                 % (len(pos), len(tri))).encode())
        f.write(np.hstack([pos, nrm]).astype("<f4").tobytes())
        faces = np.zeros(len(tri), dtype=[("n", "u1"), ("i", "<i4", 3)])
        faces["n"] = 3
        faces["i"] = tri
        f.write(faces.tobytes())


def _rgb(v):
    return {"type": "rgb", "value": [float(c) for c in v[:3]]}


def _bsdf(mat, where, dielectric_model):
    pbr = mat.get("pbrMetallicRoughness", {})
    ext = mat.get("extensions", {})
    base = pbr.get("baseColorFactor", [1, 1, 1, 1])[:3]
    metallic = pbr.get("metallicFactor", 1.0)
    rough = pbr.get("roughnessFactor", 1.0)
    spec = ext.get("KHR_materials_specular", {}).get("specularFactor", 1.0)
    ior = ext.get("KHR_materials_ior", {}).get("ior", 1.5)
    trans = ext.get("KHR_materials_transmission", {}).get("transmissionFactor", 0.0)
    two_sided = mat.get("doubleSided", False)
    if trans > 0:
        if trans != 1 or metallic != 0 or rough != 0 or "KHR_materials_volume" not in ext:
            raise ValueError(f"{where}: only smooth solid transmission 1 is mapped")
        return {"type": "dielectric", "int_ior": float(ior), "ext_ior": 1.0}
    if metallic == 1:
        if rough == 0 and all(c == 1 for c in base):
            b = {"type": "conductor", "material": "none"}
        else:
            b = {"type": "principled", "base_color": _rgb(base), "metallic": 1.0, "roughness": float(rough),
                 "specular": 0.5, "spec_tint": 0.0}
    elif metallic == 0 and spec == 0:
        b = {"type": "diffuse", "reflectance": _rgb(base)}
    elif metallic == 0 and spec == 1 and "specularColorFactor" not in ext.get("KHR_materials_specular", {}):
        b = _plastic(dielectric_model, rough, ior, [_calibrated(dielectric_model, float(rough), float(ior), c)
                                                    for c in base])
    else:
        raise ValueError(f"{where}: metallic {metallic} / specularFactor {spec} is not mapped")
    return {"type": "twosided", "bsdf": b} if two_sided else b


def _plastic(model, rough, ior, base):
    if model == "principled":
        return {"type": "principled", "base_color": _rgb(base), "metallic": 0.0, "roughness": float(rough),
                "eta": float(ior), "spec_tint": 0.0}
    if model == "roughplastic":
        return {"type": "roughplastic", "distribution": "ggx", "alpha": float(max(rough * rough, 1e-3)),
                "int_ior": float(ior), "ext_ior": 1.0, "diffuse_reflectance": _rgb(base), "nonlinear": True}
    if model == "lambert_spec":
        # Lambert c / pi plus a GGX lobe with exact dielectric Fresnel (a conductor with k = 0). blendbsdf
        # weights sum to 1, so the lobes are scaled back up: weight W on the lobe with reflectance 1 / W.
        w = 0.1
        return {"type": "blendbsdf", "weight": w,
                "bsdf_0": {"type": "diffuse", "reflectance": _rgb([c / (1 - w) for c in base])},
                "bsdf_1": {"type": "roughconductor", "distribution": "ggx", "alpha": float(max(rough * rough, 1e-3)),
                           "eta": float(ior), "k": 0.0, "specular_reflectance": {"type": "uniform", "value": 1 / w}}}
    raise ValueError(f"unknown dielectric model {model}")


def _gltf_dielectric(rough, ior, c):
    """glTF 2.0 Appendix B: fresnel_mix(ior, diffuse, specular) with specularFactor 1,
    as f(wi, wo) * cos_i in the local frame (z = normal), for a grey base colour c."""
    a2 = rough ** 4
    f0 = ((ior - 1) / (ior + 1)) ** 2

    def f(wi, wo):
        h = wi + wo
        h = h / np.linalg.norm(h)
        nl, nv, nh, vh = wi[2], wo[2], h[2], abs(wo @ h)
        fr = f0 + (1 - f0) * (1 - vh) ** 5
        d = a2 / (math.pi * (nh * nh * (a2 - 1) + 1) ** 2)
        vis = 0.5 / (nl * math.sqrt(nv * nv * (1 - a2) + a2) + nv * math.sqrt(nl * nl * (1 - a2) + a2))
        return ((1 - fr) * c / math.pi + fr * d * vis) * nl
    return f


def _mitsuba_eval(bsdf_dict):
    import mitsuba as mi
    bsdf, ctx = mi.load_dict(bsdf_dict), mi.BSDFContext()

    def f(wi, wo):
        si = mi.SurfaceInteraction3f()
        si.wi, si.n, si.sh_frame = mi.Vector3f(wo), mi.Vector3f(0, 0, 1), mi.Frame3f(mi.Vector3f(0, 0, 1))
        return bsdf.eval(ctx, si, mi.Vector3f(wi))[0]  # includes cos_i
    return f


def _white_sky_albedo(f, n=48, m=12):
    """Directional albedo of f (f * cos_i) averaged over cosine-weighted view directions (midpoint rule)."""
    total = 0.0
    for io in range(m):
        cto = math.sqrt((io + 0.5) / m)
        wo = np.array([math.sqrt(1 - cto * cto), 0.0, cto])
        for i in range(n):
            ct = (i + 0.5) / n
            st = math.sqrt(1 - ct * ct)
            for j in range(n):
                ph = 2 * math.pi * (j + 0.5) / n
                total += f(np.array([st * math.cos(ph), st * math.sin(ph), ct]), wo)
    return total * 2 * math.pi / (n * n * m)


@functools.lru_cache(maxsize=None)
def _calibration(model, rough, ior):
    """(k_g, s_g, k_m, s_m): white-sky albedo = k c + s for glTF's dielectric and Mitsuba's `model`,
    from grey base colours c = 0 and 1/2 (affine in c for glTF, principled, lambert_spec)."""
    out = []
    for make in (lambda c: _gltf_dielectric(rough, ior, c),
                 lambda c: _mitsuba_eval(_plastic(model, rough, ior, [c] * 3))):
        s0, s_half = _white_sky_albedo(make(0.0)), _white_sky_albedo(make(0.5))
        out += [2 * (s_half - s0), s0]
    return tuple(out)


@functools.lru_cache(maxsize=None)
def _calibrated(model, rough, ior, c):
    """The base colour for Mitsuba's `model` whose white-sky albedo equals glTF's at base colour c."""
    k_g, s_g, k_m, s_m = _calibration(model, rough, ior)
    target = k_g * c + s_g
    if model in ("principled", "lambert_spec"):  # affine in the base colour
        return (target - s_m) / k_m
    lo, hi = 0.0, 1.0  # roughplastic (nonlinear): monotone in the base colour, bisect
    if _white_sky_albedo(_mitsuba_eval(_plastic(model, rough, ior, [hi] * 3)), 24, 8) < target:
        raise ValueError(f"{model} cannot reach albedo {target:.3f}")
    for _ in range(14):
        mid = 0.5 * (lo + hi)
        if _white_sky_albedo(_mitsuba_eval(_plastic(model, rough, ior, [mid] * 3)), 24, 8) < target:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def scene_dict(gltf_path, width, height, spp, seed=0, max_depth=33, dielectric_model="lambert_spec",
               workdir=None):
    """The Mitsuba scene dict for the glTF at gltf_path, camera 0."""
    gltf_path = Path(gltf_path)
    doc = json.loads(gltf_path.read_text())
    bufs = _buffers(doc, gltf_path.parent)
    workdir = Path(workdir or tempfile.mkdtemp(prefix="mitsuba_scene_"))
    scene = {"type": "scene",
             "integrator": {"type": "path", "max_depth": max_depth},
             }
    lights = doc.get("extensions", {}).get("KHR_lights_punctual", {}).get("lights", [])
    camera = None
    for ni, world in _walk(doc):
        node = doc["nodes"][ni]
        if "camera" in node and camera is None:
            cam = doc["cameras"][node["camera"]]
            if cam["type"] != "perspective":
                raise ValueError(f"camera {node['camera']}: only perspective cameras are mapped")
            # glTF looks along local -Z with +X right; Mitsuba along +Z with +X left.
            m = world @ np.diag([-1.0, 1.0, -1.0, 1.0])
            camera = {"type": "perspective", "fov_axis": "y",
                      "fov": math.degrees(cam["perspective"]["yfov"]),
                      "near_clip": cam["perspective"].get("znear", 0.01),
                      "to_world": _transform(m),
                      "sampler": {"type": "independent", "sample_count": spp, "seed": seed},
                      "film": {"type": "hdrfilm", "width": width, "height": height, "rfilter": {"type": "box"},
                               "pixel_format": "rgb", "component_format": "float32"}}
        li = node.get("extensions", {}).get("KHR_lights_punctual", {}).get("light")
        if li is not None:
            light = lights[li]
            power = [c * light.get("intensity", 1.0) for c in light.get("color", [1, 1, 1])]
            if light["type"] == "point":
                scene[f"light_{ni}"] = {"type": "point", "position": [float(x) for x in world[:3, 3]],
                                        "intensity": _rgb(power)}
            elif light["type"] == "directional":
                d = -world[:3, 2]
                scene[f"light_{ni}"] = {"type": "directional", "direction": [float(x) for x in d],
                                        "irradiance": _rgb(power)}
            else:
                raise ValueError(f"light {li}: type {light['type']} is not mapped")
        if "mesh" not in node:
            continue
        normal_m = np.linalg.inv(world[:3, :3]).T
        for pi, prim in enumerate(doc["meshes"][node["mesh"]]["primitives"]):
            where = f"node {ni} mesh {node['mesh']} primitive {pi}"
            if prim.get("mode", 4) != 4:
                raise ValueError(f"{where}: only triangle lists are mapped")
            pos = _accessor(doc, bufs, prim["attributes"]["POSITION"])
            pos = pos @ world[:3, :3].T + world[:3, 3]
            tri = (_accessor(doc, bufs, prim["indices"]).reshape(-1, 3) if "indices" in prim
                   else np.arange(len(pos)).reshape(-1, 3))
            if "NORMAL" in prim["attributes"]:
                nrm = _accessor(doc, bufs, prim["attributes"]["NORMAL"]) @ normal_m.T
                nrm /= np.linalg.norm(nrm, axis=1, keepdims=True)
            else:  # flat normals: unshare the vertices
                pos = pos[tri.reshape(-1)]
                tri = np.arange(len(pos)).reshape(-1, 3)
                n = np.cross(pos[1::3] - pos[0::3], pos[2::3] - pos[0::3])
                nrm = np.repeat(n / np.linalg.norm(n, axis=1, keepdims=True), 3, axis=0)
            if np.linalg.det(world[:3, :3]) < 0:  # mirrored transform: keep CCW = front
                tri = tri[:, ::-1]
            ply = workdir / f"n{ni}_p{pi}.ply"
            _write_ply(ply, pos, nrm, tri)
            mat = doc["materials"][prim["material"]] if "material" in prim else {}
            emissive = [c * mat.get("extensions", {}).get("KHR_materials_emissive_strength", {})
                        .get("emissiveStrength", 1.0) for c in mat.get("emissiveFactor", [0, 0, 0])]
            shape = {"type": "ply", "filename": str(ply), "face_normals": False}
            if max(emissive) > 0:
                if mat.get("doubleSided", False):
                    raise ValueError(f"{where}: double-sided emitters are not mapped")
                shape["emitter"] = {"type": "area", "radiance": _rgb(emissive)}
                base = mat.get("pbrMetallicRoughness", {}).get("baseColorFactor", [1, 1, 1])
                shape["bsdf"] = {"type": "diffuse", "reflectance": _rgb(base)}
            else:
                shape["bsdf"] = _bsdf(mat, where, dielectric_model)
            scene[f"shape_{ni}_{pi}"] = shape
    if camera is None:
        raise ValueError(f"{gltf_path}: no camera")
    scene["camera"] = camera
    return scene


def _transform(m):
    import mitsuba as mi
    return mi.ScalarTransform4f(m.tolist())


if __name__ == "__main__":
    import pprint
    import sys
    import mitsuba as mi
    mi.set_variant("scalar_rgb")
    pprint.pprint(scene_dict(sys.argv[1], 64, 64, 1))

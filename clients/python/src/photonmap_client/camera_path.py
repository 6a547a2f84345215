"""Camera-path helpers: vectors from text, keyframe files, orbits, frame names.

Pure functions, no I/O beyond reading a keyframes file, so they are unit-tested
without a server.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Sequence

Vec3 = tuple[float, float, float]

#: The pose of cornell-glass's camera; the orbit default when none is given.
DEFAULT_EYE: Vec3 = (0.0, 0.0, 3.9)
DEFAULT_TARGET: Vec3 = (0.0, 0.0, 0.0)
DEFAULT_UP: Vec3 = (0.0, 1.0, 0.0)
DEFAULT_YFOV = 0.8  # the server's default (docs/api.md)


def parse_vec3(text: str) -> Vec3:
    """``"x,y,z"`` -> a 3-tuple of finite floats; ValueError names the problem."""
    parts = [p.strip() for p in text.split(",")]
    if len(parts) != 3:
        raise ValueError(f"expected x,y,z (three comma-separated numbers), got {text!r}")
    try:
        v = tuple(float(p) for p in parts)
    except ValueError:
        raise ValueError(f"expected x,y,z (three numbers), got {text!r}") from None
    if not all(math.isfinite(c) for c in v):
        raise ValueError(f"coordinates must be finite, got {text!r}")
    return v  # type: ignore[return-value]


def format_vec3(v: Sequence[float]) -> str:
    """The query-string form of a vector: ``"x,y,z"`` with no spaces."""
    if len(v) != 3:
        raise ValueError(f"a vector needs 3 components, got {len(v)}")
    return ",".join(_fmt(float(c)) for c in v)


def _fmt(c: float) -> str:
    # repr round-trips a float exactly; drop a trailing ".0" for readability.
    s = repr(c)
    return s[:-2] if s.endswith(".0") else s


def _sub(a: Sequence[float], b: Sequence[float]) -> Vec3:
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def _dot(a: Sequence[float], b: Sequence[float]) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _norm(a: Sequence[float]) -> Vec3:
    n = math.sqrt(_dot(a, a))
    if n == 0.0:
        raise ValueError("zero-length vector")
    return (a[0] / n, a[1] / n, a[2] / n)


def _cross(a: Sequence[float], b: Sequence[float]) -> Vec3:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _rotate(v: Sequence[float], axis: Sequence[float], angle: float) -> Vec3:
    """Rodrigues' rotation of v about the unit axis by angle (radians)."""
    c, s = math.cos(angle), math.sin(angle)
    k_x_v = _cross(axis, v)
    k_d_v = _dot(axis, v)
    return tuple(v[i] * c + k_x_v[i] * s + axis[i] * k_d_v * (1.0 - c) for i in range(3))  # type: ignore[return-value]


def orbit_poses(frames: int, eye: Sequence[float] = DEFAULT_EYE,
                target: Sequence[float] = DEFAULT_TARGET, up: Sequence[float] = DEFAULT_UP,
                yfov: float = DEFAULT_YFOV, degrees: float = 360.0) -> list[dict]:
    """``frames`` poses turning ``eye`` about the ``up`` axis through ``target``.

    The distance to the target and the elevation stay constant. A full turn
    (360°) does not repeat the first pose at the end, so the frames loop
    seamlessly; a partial arc includes both ends.
    """
    if frames < 1:
        raise ValueError(f"an orbit needs at least 1 frame, got {frames}")
    if not (0.0 < yfov < math.pi):
        raise ValueError(f"yfov must be in (0, pi) radians, got {yfov}")
    axis = _norm(up)
    offset = _sub(eye, target)
    if _dot(offset, offset) == 0.0:
        raise ValueError("eye and target coincide")
    full_turn = math.isclose(abs(degrees), 360.0)
    steps = frames if full_turn or frames == 1 else frames - 1
    poses = []
    for i in range(frames):
        angle = math.radians(degrees) * i / steps
        o = _rotate(offset, axis, angle)
        poses.append({
            "eye": [target[0] + o[0], target[1] + o[1], target[2] + o[2]],
            "target": [float(c) for c in target],
            "up": [float(c) for c in up],
            "yfov": float(yfov),
        })
    return poses


def orbit_pivot(eye: Sequence[float], target: Sequence[float]) -> Vec3:
    """The point to orbit for a camera looking from ``eye`` towards ``target``.

    A camera's target is often just one unit ahead (glTF cameras have none);
    orbiting that would spin the camera in place. Scenes are usually modelled
    around the origin, so the pivot is the point of the view ray nearest the
    origin, when that lies ahead of the eye; otherwise ``target`` itself.
    """
    forward = _norm(_sub(target, eye))
    t = -_dot(eye, forward)
    if t <= 1e-3:
        return tuple(float(c) for c in target)  # type: ignore[return-value]
    return (eye[0] + forward[0] * t, eye[1] + forward[1] * t, eye[2] + forward[2] * t)


def orbit_start(scene: dict | None) -> tuple[Vec3, Vec3, float]:
    """(eye, pivot, yfov) for an orbit of ``scene``: its camera 0 when the
    scene resource lists ``camera_poses``, else the Cornell boxes' camera."""
    poses = (scene or {}).get("camera_poses") or []
    if poses and isinstance(poses[0], dict) and "eye" in poses[0] and "target" in poses[0]:
        p = poses[0]
        eye = tuple(float(c) for c in p["eye"])
        return eye, orbit_pivot(eye, p["target"]), float(p.get("yfov", DEFAULT_YFOV))  # type: ignore[return-value]
    return DEFAULT_EYE, DEFAULT_TARGET, DEFAULT_YFOV


def _check_pose(pose: object, where: str) -> dict:
    if not isinstance(pose, dict):
        raise ValueError(f"{where}: expected an object with eye and target")
    for key in ("eye", "target"):
        if key not in pose:
            raise ValueError(f"{where}: missing {key!r}")
    for key in ("eye", "target", "up"):
        if key in pose:
            v = pose[key]
            if (not isinstance(v, list) or len(v) != 3
                    or not all(isinstance(c, (int, float)) and not isinstance(c, bool) for c in v)):
                raise ValueError(f"{where}.{key}: expected [x, y, z], got {v!r}")
    if "yfov" in pose and not isinstance(pose["yfov"], (int, float)):
        raise ValueError(f"{where}.yfov: expected a number, got {pose['yfov']!r}")
    unknown = set(pose) - {"eye", "target", "up", "yfov"}
    if unknown:
        raise ValueError(f"{where}: unknown key(s) {', '.join(sorted(unknown))}")
    return pose


def path_body_from_json(text: str, frames: int | None = None) -> dict:
    """The ``POST /paths`` body from keyframes JSON.

    ``text`` is a JSON document or the name of a file holding one. Accepted
    shapes: a list of keyframes, ``{"keyframes": [...], "frames": N}`` or
    ``{"poses": [...]}``. ``frames`` (the CLI's ``--frames``) overrides the
    document's frame count; keyframes with no frame count anywhere get one
    frame per keyframe.
    """
    source = "keyframes"
    if not text.lstrip().startswith(("[", "{")) and os.path.exists(text):
        source = text
        with open(text, encoding="utf-8") as f:
            text = f.read()
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as e:
        raise ValueError(f"{source}: not valid JSON: {e}") from None
    if isinstance(doc, list):
        doc = {"keyframes": doc}
    if not isinstance(doc, dict):
        raise ValueError(f"{source}: expected a list of keyframes or an object")
    if "poses" in doc:
        if "keyframes" in doc:
            raise ValueError(f"{source}: give either keyframes or poses, not both")
        poses = doc["poses"]
        if not isinstance(poses, list) or not poses:
            raise ValueError(f"{source}: poses must be a non-empty list")
        for i, p in enumerate(poses):
            _check_pose(p, f"{source}: poses[{i}]")
        return {"poses": poses}
    keyframes = doc.get("keyframes")
    if not isinstance(keyframes, list) or not keyframes:
        raise ValueError(f"{source}: keyframes must be a non-empty list")
    for i, k in enumerate(keyframes):
        _check_pose(k, f"{source}: keyframes[{i}]")
    unknown = set(doc) - {"keyframes", "frames"}
    if unknown:
        raise ValueError(f"{source}: unknown key(s) {', '.join(sorted(unknown))}")
    n = frames if frames is not None else doc.get("frames", len(keyframes))
    if not isinstance(n, int) or isinstance(n, bool) or n < 1:
        raise ValueError(f"{source}: frames must be a positive integer, got {n!r}")
    return {"keyframes": keyframes, "frames": n}


def frame_filename(index: int, count: int, ext: str = "png", prefix: str = "frame_") -> str:
    """``frame_0007.png``: zero-padded so that names sort in frame order."""
    if index < 0 or (count > 0 and index >= count):
        raise ValueError(f"frame index {index} outside 0..{count - 1}")
    width = max(4, len(str(max(count - 1, 0))))
    return f"{prefix}{index:0{width}d}.{ext.lstrip('.')}"


def format_from_filename(path: str) -> str:
    """``png`` or ``exr`` from an output file name; ValueError otherwise."""
    ext = os.path.splitext(path)[1].lower()
    if ext == ".png":
        return "png"
    if ext == ".exr":
        return "exr"
    raise ValueError(f"{path}: output must end in .png or .exr")

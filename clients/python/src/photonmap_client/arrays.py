"""Frames as numpy arrays: float32 (H, W, 3), linear radiance.

EXR frames are read with the PyPI ``OpenEXR`` module (3.x) and keep their
values (no clipping); PNG frames are decoded by png_codec and
mapped back through the inverse sRGB curve, so they are linear too but only
as exact as 8 bits after the server's exposure and tone curve.
Both are optional: ``pip install 'photonmap_client[numpy]'``.
"""

from __future__ import annotations

import os
import tempfile
from typing import Any

from . import png_codec


def _numpy():
    try:
        import numpy
    except ImportError:
        raise ImportError("to_numpy() needs numpy: pip install 'photonmap_client[numpy]'") from None
    return numpy


def exr_layers(data: bytes) -> dict[str, Any]:
    """Every layer of an EXR as float32 arrays: ``{"combined": (H, W, 3), "Z": (H, W), ...}``."""
    np = _numpy()
    try:
        import OpenEXR
    except ImportError:
        raise ImportError("reading EXR frames needs the OpenEXR module: "
                          "pip install 'photonmap_client[numpy]'") from None
    if not hasattr(OpenEXR, "File"):
        raise ImportError("OpenEXR >= 3.2 (with OpenEXR.File) is needed: pip install -U OpenEXR")
    # OpenEXR.File reads only named files.
    fd, name = tempfile.mkstemp(suffix=".exr")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        with OpenEXR.File(name) as exr:
            channels = exr.channels()
            out = {key: np.array(ch.pixels, dtype=np.float32) for key, ch in channels.items()}  # copies: close() frees
    finally:
        os.unlink(name)
    # Plain R, G, B are the combined layer (what viewers show); normal.X/Y/Z come apart.
    if "RGB" in out and "combined" not in out:
        out["combined"] = out["RGB"]
    if all(f"normal.{c}" in out for c in "XYZ"):
        out["normal"] = np.stack([out.pop(f"normal.{c}") for c in "XYZ"], axis=-1)
    return out


def exr_to_numpy(data: bytes, layer: str = "combined"):
    layers = exr_layers(data)
    if layer not in layers:
        names = sorted(k for k in layers if k != "RGB")
        raise KeyError(f"layer {layer!r} is not in this EXR (it has {', '.join(names)})")
    return layers[layer]


def png_to_numpy(data: bytes):
    """An 8-bit PNG as linear float32 (H, W, 3): sRGB decoded."""
    np = _numpy()
    w, h, c, pixels = png_codec.decode(data)
    img = np.frombuffer(pixels, dtype=np.uint8).reshape(h, w, c)
    img = img[..., :3] if c >= 3 else np.repeat(img[..., :1], 3, axis=-1)
    v = img.astype(np.float32) / 255.0
    return np.where(v <= 0.04045, v / 12.92, ((v + 0.055) / 1.055) ** 2.4).astype(np.float32)

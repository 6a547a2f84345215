"""The files `photonmap render` writes: EXR header attributes (read with the
PyPI OpenEXR module), half floats, the auxiliary layers, --exposure and the
tone curve of the PNG."""

from __future__ import annotations

import json
import math
import sys

import pytest

from conftest import CORNELL, REPO, TINY

sys.path.insert(0, str(REPO / "clients" / "python" / "src"))
from photonmap_client import png_codec  # noqa: E402


def png_pixels(path) -> bytes:
    """RGB bytes of the PNG (decoded by the Python client's codec)."""
    return png_codec.decode(path.read_bytes())[3]


def test_exposure_and_tone_curve_change_the_png(run, tmp_path):
    outs = {}
    for name, extra in {"base": [], "bright": ["--exposure", "4"], "aces": ["--exposure", "4", "--tonemap", "aces"]}.items():
        r = run("render", CORNELL, *TINY, "--out", tmp_path / f"{name}.exr", "--quiet", *extra)
        assert r.returncode == 0, r.stderr
        outs[name] = png_pixels(tmp_path / f"{name}.png")
    mean = {k: sum(v) / len(v) for k, v in outs.items()}
    assert mean["bright"] > mean["base"] * 1.3
    # Clip burns highlights out at exposure 4; the filmic curve keeps fewer pixels at 255.
    assert outs["aces"].count(255) < outs["bright"].count(255)
    r = run("render", CORNELL, *TINY, "--out", tmp_path / "x.exr", "--tonemap", "sepia")
    assert r.returncode == 64


@pytest.fixture(scope="module")
def exr_module():
    return pytest.importorskip("OpenEXR", reason="PyPI OpenEXR not installed (scripts/python-venv.sh installs it)")


def read_exr(module, path):
    """(header, {layer: pixels}) copied out: closing the File clears both."""
    import numpy as np
    with module.File(str(path)) as f:
        return dict(f.header()), {k: np.array(c.pixels) for k, c in f.channels().items()}


def test_exr_header_carries_how_the_frame_was_made(run, tmp_path, exr_module):
    import numpy as np
    out = tmp_path / "m.exr"
    eye, target = (0.4, 1.1, 3.0), (0.0, 0.9, 0.0)
    r = run("render", CORNELL, *TINY, "--seed", "7", "--out", out, "--quiet", "--no-png", "--aux",
            "--eye", ",".join(map(str, eye)), "--target", ",".join(map(str, target)), "--yfov", "0.7")
    assert r.returncode == 0, r.stderr
    h, ch = read_exr(exr_module, out)
    assert h["software"].startswith("photonmap ")
    assert h["photonmap.scene_id"] == "cornell-glass"
    assert h["photonmap.seed"] == "7"
    assert h["photonmap.render.width"] == 32 and h["photonmap.render.spp"] == 1
    assert h["photonmap.photons.global_photons"] == 5000 and h["photonmap.photons.caustics"] == "auto"
    assert any(k.startswith("photonmap.time.") and "photon tracing" in k for k in h)
    assert any(k == "photonmap.time.render total" for k in h)
    assert np.allclose(h["chromaticities"], (0.64, 0.33, 0.30, 0.60, 0.15, 0.06, 0.3127, 0.3290), atol=1e-4)
    # worldToNDC (row vectors, homogeneous divide) maps the target to the image centre
    # and worldToCamera puts it straight ahead at its distance.
    def project(m, p):
        v = np.array([*p, 1.0]) @ np.array(m, dtype=np.float64)
        return v[:3] / v[3]
    assert np.allclose(project(h["worldToNDC"], target)[:2], (0.5, 0.5), atol=1e-5)
    cam = np.array([*target, 1.0]) @ np.array(h["worldToCamera"], dtype=np.float64)
    assert np.allclose(cam[:2], 0, atol=1e-5) and cam[2] == pytest.approx(math.dist(eye, target), rel=1e-5)
    for name in ("combined", "direct", "albedo"):
        assert ch[name].shape == (24, 32, 3) and ch[name].dtype == np.float32
    assert all(f"normal.{c}" in ch for c in "XYZ")
    z = ch["Z"]
    hit = np.isfinite(z)  # the box is open at the front: some rays leave the scene
    assert z.shape == (24, 32) and hit.mean() > 0.5
    assert z[hit].max() < 10 and z[hit].min() > 0.1
    n = np.stack([ch[f"normal.{c}"] for c in "XYZ"], axis=-1)
    assert np.allclose(np.linalg.norm(n[hit], axis=-1), 1.0, atol=1e-3) and (n[~hit] == 0).all()
    alb = ch["albedo"]
    assert alb.min() >= 0 and alb.max() <= 1 and alb[hit].max() > 0.2 and (alb[~hit] == 0).all()
    assert "albedo" not in json.dumps(list(h.keys()))  # aux are channels, not attributes


def test_half_option_and_layer_naming(run, tmp_path, exr_module):
    import numpy as np
    full, half = tmp_path / "f.exr", tmp_path / "h.exr"
    for out, extra in ((full, []), (half, ["--half"])):
        r = run("render", CORNELL, *TINY, "--out", out, "--quiet", "--no-png", "--aux", *extra)
        assert r.returncode == 0, r.stderr
    (_, fc), (_, gc) = read_exr(exr_module, full), read_exr(exr_module, half)
    assert set(fc) == set(gc)
    assert gc["combined"].dtype == np.float16 and gc["Z"].dtype == np.float32
    assert np.allclose(gc["combined"].astype(np.float32), fc["combined"], rtol=2e-3, atol=1e-4)
    # Layer channels keep the <layer>.R naming (plain R,G,B = combined) for every reader.
    assert half.stat().st_size < full.stat().st_size
    raw = full.read_bytes()[:20000]
    for c in (b"combined.R", b"direct.G", b"albedo.B", b"normal.X", b"Z\x00", b"R\x00"):
        assert c in raw, c

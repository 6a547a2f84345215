"""What a new user meets first: help for each command, arguments refused
before any rendering, --quiet, Ctrl-C, and `info`."""

from __future__ import annotations

import re
import signal
import subprocess
import time
from pathlib import Path

import pytest

from conftest import CORNELL, EMPTY, REPO, TINY


def test_render_help_describes_every_flag_the_parser_knows(run):
    r = run("render", "--help")
    assert r.returncode == 0, r.stderr
    flags = re.findall(r"^  (--[a-z-]+)", r.stdout, re.M)
    for needed in ("--out", "--png", "--png-layer", "--exposure", "--tonemap", "--eye", "--target", "--up",
                   "--yfov", "--quiet", "--global-k", "--caustic-k", "--half", "--aux", "--set", "--threads"):
        assert needed in flags, needed
    # Each flag in the help is one the parser accepts. (The trailing arguments make
    # every command line fail while parsing, so nothing renders.)
    for flag in flags:
        p = run("render", str(CORNELL), flag, "1", "extra-positional", "--not-an-option")
        assert p.returncode == 64 and f"unknown option '{flag}'" not in p.stderr, (flag, p.stderr)
    # ...and each comes with a description.
    for line in r.stdout.splitlines():
        if line.startswith("  --"):
            assert len(line.split(None, 2)) >= 2, line
    assert run("help", "render").stdout == r.stdout
    info = run("info", "--help")
    assert info.returncode == 0 and "every material" in info.stdout


def test_help_points_only_at_files_the_repository_has(run):
    for command in ("render", "info"):
        text = run(command, "--help").stdout
        assert "README \"" not in text, f"{command} --help names a README section: name a docs/ page"
        for doc in re.findall(r"\b((?:docs|bench|service|clients)/[\w./-]+\.(?:md|json))", text):
            assert (REPO / doc).is_file(), f"{command} --help names {doc}, which the repository lacks"
    # The info options' descriptions start in one column.
    info = run("info", "--help").stdout
    columns = {len(m.group(1)) for m in re.finditer(r"^(  --\S+(?: \S+)?\s+)\S", info, re.M)}
    assert len(columns) == 1, info


def test_k_was_split(run):
    r = run("render", CORNELL, "--k", "32")
    assert r.returncode == 64 and "--global-k" in r.stderr and "--caustic-k" in r.stderr


def test_unwritable_outputs_fail_before_rendering(run, tmp_path):
    # (Root writes anywhere, so no read-only directory here: a file where a directory should be.)
    (tmp_path / "file").write_text("")
    for args in (["--out", tmp_path / "missing" / "x.exr"], ["--out", tmp_path / "ok.exr", "--png", tmp_path / "file" / "x.png"],
                 ["--out", tmp_path]):
        t0 = time.monotonic()
        r = run("render", CORNELL, *args, "--global-photons", "5000000")  # a long build if it ever started
        assert r.returncode == 64, (args, r.stderr)
        assert "photon" not in r.stderr, "refused only after the build started"
        assert time.monotonic() - t0 < 20
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]


def test_unknown_and_absent_layers_exit_64_with_nothing_written(run, tmp_path):
    out = tmp_path / "x.exr"
    r = run("render", CORNELL, "--out", out, "--png-layer", "nope", *TINY)
    assert r.returncode == 64 and "unknown layer" in r.stderr
    # cornell-empty has no specular surface: no caustic layer.
    r = run("render", EMPTY, "--out", out, "--png-layer", "caustic", *TINY)
    assert r.returncode == 64 and "does not call for" in r.stderr, r.stderr
    assert "render" not in r.stdout
    assert list(tmp_path.iterdir()) == []


def test_quiet_prints_nothing_on_success(run, tmp_path):
    r = run("render", CORNELL, "--out", tmp_path / "q.exr", "--quiet", *TINY)
    assert r.returncode == 0, r.stderr
    assert r.stdout == "" and r.stderr == ""
    assert (tmp_path / "q.exr").stat().st_size > 0 and (tmp_path / "q.png").stat().st_size > 0


def test_camera_flags(run, tmp_path):
    r = run("render", CORNELL, "--eye", "0,1,2", *TINY, "--out", tmp_path / "a.exr")
    assert r.returncode == 64 and "--target" in r.stderr
    r = run("render", CORNELL, "--eye", "0,1,nan", "--target", "0,1,0", *TINY, "--out", tmp_path / "a.exr")
    assert r.returncode == 64
    r = run("render", CORNELL, "--yfov", "4", *TINY, "--out", tmp_path / "a.exr")
    assert r.returncode == 64
    r = run("render", CORNELL, "--eye", "0.3,1,2.5", "--target", "0,0.8,0", "--up", "0,1,0", "--yfov", "0.9",
            *TINY, "--out", tmp_path / "b.exr", "--quiet")
    assert r.returncode == 0, r.stderr
    r = run("render", CORNELL, *TINY, "--out", tmp_path / "c.exr", "--quiet")
    assert (tmp_path / "b.png").read_bytes() != (tmp_path / "c.png").read_bytes()


def test_ctrl_c_cancels_with_130_and_writes_nothing(cli, tmp_path):
    out = tmp_path / "big.exr"
    p = subprocess.Popen([str(cli), "render", str(CORNELL), "--out", str(out), "--global-photons", "50000000"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, stdin=subprocess.DEVNULL, text=True)
    try:
        # Wait for the photon build to be under way (its progress line), at most 30 s.
        deadline = time.monotonic() + 30
        seen = ""
        while time.monotonic() < deadline and "photons" not in seen:
            seen += p.stderr.readline()
        assert "photons" in seen, seen
        p.send_signal(signal.SIGINT)
        rc = p.wait(timeout=30)
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()
    assert rc == 130, p.stderr.read()
    assert list(tmp_path.iterdir()) == []


def test_info_lists_every_material(run):
    r = run("info", CORNELL)
    assert r.returncode == 0, r.stderr
    text = r.stderr
    assert "materials:" in text
    n = int(re.search(r"(\d+) materials", text).group(1))
    assert len(re.findall(r"^    d [\d.]+ [\d.]+ [\d.]+  s ", text, re.M)) == n
    assert len(re.findall(r"^    roughness [\d.]+", text, re.M)) == n


def test_info_lists_textures_with_size_format_and_users(run):
    # A Khronos sample model beside the checkout (skipped where the corpus is absent):
    # one 256x256 PNG, read as sRGB by its one material's baseColorTexture.
    box = REPO.parent / "shared" / "external" / "gltf-sample-assets" / "Models" / "BoxTextured" / "glTF-Binary" / "BoxTextured.glb"
    if not box.exists():
        box = Path("/work/shared/external/gltf-sample-assets/Models/BoxTextured/glTF-Binary/BoxTextured.glb")
    if not box.exists():
        pytest.skip("no gltf-sample-assets corpus")
    r = run("info", box)
    assert r.returncode == 0, r.stderr
    assert "textures: 1 decoded" in r.stderr
    assert re.search(r"^  0: textures\[0\] images\[0\]  256x256  PNG 8-bit RGB  sRGB$", r.stderr, re.M), r.stderr
    assert re.search(r"^      material 0 'Texture' baseColorTexture \(TEXCOORD_0\)$", r.stderr, re.M), r.stderr
    # An untextured scene says so.
    assert "textures: 0 decoded" in run("info", CORNELL).stderr

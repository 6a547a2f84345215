"""The photonmap-client CLI as a subprocess against a real photonmapd."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from conftest import REPO, SMALL_PHOTONS
from photonmap_client.cli import png_size

SRC = REPO / "clients" / "python" / "src"
SMALL = ["--width", "64", "--height", "64", "--spp", "1", "--gather-rays", "8"]


def cli(server, *args, expect=0, timeout=120):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(SRC), os.environ.get("PYTHONPATH", "")]))
    r = subprocess.run([sys.executable, "-m", "photonmap_client", "--server", server.url, *map(str, args)],
                       capture_output=True, text=True, timeout=timeout, env=env)
    assert r.returncode == expect, f"exit {r.returncode}\nstdout: {r.stdout}\nstderr: {r.stderr}"
    return r


@pytest.fixture(scope="module")
def scene_id(server, scene_path):
    r = cli(server, "upload", scene_path, "--global-photons", SMALL_PHOTONS["global_photons"],
            "--caustic-photons", SMALL_PHOTONS["caustic_photons"])
    sid = r.stdout.strip()
    assert len(sid) == 16, r.stdout
    # The progress bar went to stderr and ended at 100 %.
    assert "100%" in r.stderr and "ready" in r.stderr
    return sid


def test_upload_twice_is_the_same_scene(server, scene_path, scene_id):
    r = cli(server, "upload", scene_path, "--global-photons", SMALL_PHOTONS["global_photons"],
            "--caustic-photons", SMALL_PHOTONS["caustic_photons"], "--quiet")
    assert r.stdout.strip() == scene_id and r.stderr == ""


def test_status(server, scene_id):
    r = cli(server, "status", scene_id)
    assert f"id        {scene_id}" in r.stdout and "status    ready" in r.stdout
    doc = json.loads(cli(server, "status", scene_id, "--json").stdout)
    assert doc["id"] == scene_id and doc["status"] == "ready"


def test_render_png_exr_and_eye(server, scene_id, tmp_path):
    png = tmp_path / "f.png"
    r = cli(server, "render", scene_id, "--out", png, *SMALL, "--camera", "0", "--layer", "caustic")
    assert png_size(png.read_bytes()) == (64, 64)
    assert "64x64" in r.stderr and "gather" in r.stderr
    exr = tmp_path / "f.exr"
    cli(server, "render", scene_id, "--out", exr, *SMALL)
    assert exr.read_bytes()[:4] == b"\x76\x2f\x31\x01"
    eye = tmp_path / "eye.png"
    cli(server, "render", scene_id, "--out", eye, *SMALL, "--eye", "-0.8,0.2,3.6", "--target", "0,0,0")
    assert eye.read_bytes() != png.read_bytes()


def test_path_orbit_saves_pngs(server, scene_id, tmp_path):
    out = tmp_path / "orbit"
    r = cli(server, "path", scene_id, "--orbit", "3", "--out-dir", out, "-j", "3", *SMALL)
    files = sorted(p.name for p in out.iterdir())
    assert files == ["frame_0000.png", "frame_0001.png", "frame_0002.png"]
    assert all(png_size((out / f).read_bytes()) == (64, 64) for f in files)
    assert "wrote 3 frames" in r.stderr


def test_orbit_starts_at_the_scene_camera(server, scene_id, tmp_path):
    from photonmap_client import Client
    scene = Client(server.url).scene(scene_id)
    if not scene.get("camera_poses"):
        pytest.skip("this photonmapd lists no camera_poses: the orbit starts from the default pose")
    out = tmp_path / "o"
    cli(server, "path", scene_id, "--orbit", "2", "--out-dir", out, *SMALL)
    cam0 = tmp_path / "cam0.png"
    cli(server, "render", scene_id, "--out", cam0, "--camera", "0", *SMALL)
    assert (out / "frame_0000.png").read_bytes() == cam0.read_bytes()


def test_path_keyframes_file(server, scene_id, tmp_path):
    kf = tmp_path / "kf.json"
    kf.write_text(json.dumps({"keyframes": [{"eye": [0, 0, 3.9], "target": [0, 0, 0]},
                                            {"eye": [1, 0.5, 3.5], "target": [0, 0, 0]}], "frames": 4}))
    out = tmp_path / "kf"
    cli(server, "path", scene_id, "--keyframes", kf, "--out-dir", out, *SMALL)
    assert len(list(out.glob("frame_*.png"))) == 4


def test_errors_exit_with_the_server_code(server, scene_id, tmp_path):
    r = cli(server, "status", "0123456789abcdef", expect=1)
    assert "not_found" in r.stderr and "HTTP 404" in r.stderr
    r = cli(server, "render", scene_id, "--out", tmp_path / "x.png", "--width", "-3", expect=1)
    assert "bad_request" in r.stderr
    r = cli(server, "path", scene_id, "--keyframes", "[oops", "--out-dir", tmp_path / "p", expect=2)
    assert "not valid JSON" in r.stderr


def test_delete(server, scene_path):
    r = cli(server, "upload", scene_path, "--global-photons", "20000", "--caustic-photons", "50000",
            "--seed", "9", "--no-wait", "--quiet")
    sid = r.stdout.strip()
    cli(server, "delete", sid)
    assert "not_found" in cli(server, "status", sid, expect=1).stderr


def test_unreachable_server_exits_3():
    from conftest import free_port
    env = dict(os.environ, PYTHONPATH=str(SRC))
    r = subprocess.run([sys.executable, "-m", "photonmap_client", "--server", f"http://127.0.0.1:{free_port()}",
                        "health"], capture_output=True, text=True, timeout=30, env=env)
    assert r.returncode == 3 and "cannot reach" in r.stderr


def test_upload_takes_the_light_parameters(server, scene_path):
    r = cli(server, "upload", scene_path, "--global-photons", "20000", "--caustic-photons", "50000",
            "--environment", "0.25,0.5,1", "--no-default-light", "--no-wait", "--quiet")
    sid = r.stdout.strip()
    status = json.loads(cli(server, "status", sid, "--json").stdout)
    assert status["lighting"] == {"environment": [0.25, 0.5, 1.0], "default_light": False}
    assert any(light["type"] == "environment" for light in status["lights"]), status["lights"]
    cli(server, "delete", sid)


def test_scenes_lists_names(server, scene_id):
    r = cli(server, "scenes")
    line = next(ln for ln in r.stdout.splitlines() if ln.startswith(scene_id))
    assert "cornell-glass.gltf" in line.split()[1], r.stdout


def test_upload_name_labels_the_scene(server, scene_path):
    r = cli(server, "upload", scene_path, "--global-photons", "20000", "--caustic-photons", "50001",
            "--name", "labelled box", "--no-wait", "--quiet")
    sid = r.stdout.strip()
    assert json.loads(cli(server, "status", sid, "--json").stdout)["name"] == "labelled box"
    listing = cli(server, "scenes").stdout
    assert any(ln.startswith(sid) and "labelled box" in ln for ln in listing.splitlines()), listing
    cli(server, "delete", sid)


def test_a_gltf_whose_bin_is_missing_is_a_one_line_error(tmp_path):
    from conftest import free_port
    gltf = tmp_path / "scene.gltf"
    gltf.write_text(json.dumps({"asset": {"version": "2.0"},
                                "buffers": [{"uri": "scene.bin", "byteLength": 12}]}))
    env = dict(os.environ, PYTHONPATH=str(SRC))
    r = subprocess.run([sys.executable, "-m", "photonmap_client", "--server", f"http://127.0.0.1:{free_port()}",
                        "upload", str(gltf)], capture_output=True, text=True, timeout=30, env=env)
    assert r.returncode == 2, r.stderr
    assert "Traceback" not in r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "scene.bin" in lines[0] and lines[0].startswith("photonmap-client: upload:"), lines

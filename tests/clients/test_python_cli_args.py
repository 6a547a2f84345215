"""Unit tests of the photonmap-client command line: parsing only, no server."""

import pytest

from photonmap_client.cli import (normalize_argv, parse_args, path_body_from_args, png_size,
                                  settings_from_args, summarize_scene)


def test_upload_photon_settings_map_to_api_names():
    a = parse_args(["upload", "scene.glb", "--global-photons", "20000", "--caustic-photons", "50000",
                    "--caustics", "off", "--global-radius", "0.1", "--seed", "7"])
    assert a.command == "upload" and a.scene == "scene.glb"
    assert settings_from_args(a) == {"global_photons": 20000, "caustic_photons": 50000, "caustics": "off",
                                     "global_radius": 0.1, "seed": 7}
    assert a.server == "http://127.0.0.1:8080"


def test_upload_light_flags():
    a = parse_args(["upload", "s.glb", "--environment", "0.1,0.2,0.3", "--no-default-light"])
    assert a.environment == (0.1, 0.2, 0.3) and a.default_light is False
    assert parse_args(["upload", "s.glb", "--environment", "2"]).environment == (2.0, 2.0, 2.0)
    a = parse_args(["upload", "s.glb"])
    assert a.environment is None and a.default_light is None  # left to the server
    assert "environment" not in settings_from_args(a)


def test_upload_name():
    assert parse_args(["upload", "s.glb", "--name", "my box"]).name == "my box"
    assert parse_args(["upload", "s.glb"]).name is None  # the client then sends the file's name
    assert "name" not in settings_from_args(parse_args(["upload", "s.glb", "--name", "x"]))


@pytest.mark.parametrize("value", ["1,2", "-1,0,0", "nan", "white"])
def test_upload_refuses_a_bad_environment(value, capsys):
    with pytest.raises(SystemExit) as e:
        parse_args(["upload", "s.glb", "--environment", value])
    assert e.value.code == 2 and "radiance" in capsys.readouterr().err


def test_upload_rejects_bad_toggle(capsys):
    with pytest.raises(SystemExit) as e:
        parse_args(["upload", "s.glb", "--global-map", "maybe"])
    assert e.value.code == 2
    assert "auto, on or off" in capsys.readouterr().err


def test_server_before_or_after_the_command(monkeypatch):
    monkeypatch.delenv("PHOTONMAP_SERVER", raising=False)
    assert parse_args(["--server", "http://a:1", "status", "x"]).server == "http://a:1"
    assert parse_args(["status", "x", "--server", "http://b:2"]).server == "http://b:2"
    monkeypatch.setenv("PHOTONMAP_SERVER", "http://env:3")
    assert parse_args(["status", "x"]).server == "http://env:3"


def test_render_camera_index_and_settings():
    a = parse_args(["render", "abc", "--out", "f.png", "--camera", "0", "--width", "64", "--height", "32",
                    "--spp", "2", "--layer", "caustic", "--seed", "3"])
    assert (a.id, a.out, a.format, a.camera, a.layer) == ("abc", "f.png", "png", 0, "caustic")
    assert settings_from_args(a) == {"width": 64, "height": 32, "spp": 2, "seed": 3}


def test_render_eye_target_with_negative_numbers():
    a = parse_args(["render", "abc", "--out", "f.exr", "--eye", "-1,2,-3.5", "--target", "0,0,0",
                    "--up", "-0,1,0", "--yfov", "0.7"])
    assert a.format == "exr"
    assert a.eye == (-1.0, 2.0, -3.5) and a.target == (0.0, 0.0, 0.0) and a.yfov == 0.7


def test_normalize_argv_only_touches_vector_flags():
    assert normalize_argv(["--eye", "-1,0,0", "--width", "-5"]) == ["--eye=-1,0,0", "--width", "-5"]
    assert normalize_argv(["--target", ".5,0,0"]) == ["--target", ".5,0,0"]
    assert normalize_argv(["--up", "-.5,1,0"]) == ["--up=-.5,1,0"]


@pytest.mark.parametrize("argv, message", [
    (["render", "x", "--out", "f.jpg"], "must end in .png or .exr"),
    (["render", "x", "--out", "f.png", "--camera", "1", "--eye", "0,0,1", "--target", "0,0,0"], "not both"),
    (["render", "x", "--out", "f.png", "--eye", "0,0,1"], "go together"),
    (["render", "x", "--out", "f.png", "--yfov", "0.5"], "need --eye and --target"),
    (["render", "x", "--out", "f.png", "--eye", "0,0", "--target", "0,0,0"], "x,y,z"),
    (["render", "x", "--out", "f.png", "--layer", "bogus"], "invalid choice"),
    (["render", "x"], "--out"),
    (["path", "x", "--out-dir", "d"], "one of the arguments --keyframes --orbit is required"),
    (["path", "x", "--orbit", "3", "--keyframes", "[]", "--out-dir", "d"], "not allowed with"),
    (["path", "x", "--orbit", "0", "--out-dir", "d"], "positive integer"),
    (["path", "x", "--orbit", "3", "--frames", "5", "--out-dir", "d"], "--frames is for --keyframes"),
    (["path", "x", "--keyframes", "[]", "--eye", "0,0,1", "--out-dir", "d"], "keyframes carry their own"),
    (["path", "x", "--orbit", "3"], "--out-dir"),
    (["path", "x", "--orbit", "3", "--eye", "0,0,1", "--out-dir", "d"], "go together"),
    ([], "required"),
])
def test_usage_errors_exit_2(argv, message, capsys):
    with pytest.raises(SystemExit) as e:
        parse_args(argv)
    assert e.value.code == 2
    assert message in capsys.readouterr().err


def test_path_orbit_becomes_poses():
    a = parse_args(["path", "x", "--orbit", "6", "--out-dir", "d", "--eye", "0,1,4", "--target", "0,1,0",
                    "-j", "2", "--width", "64"])
    body = path_body_from_args(a)
    assert list(body) == ["poses"] and len(body["poses"]) == 6
    assert body["poses"][0]["eye"] == pytest.approx([0, 1, 4])
    assert a.jobs == 2 and a.format == "png" and settings_from_args(a) == {"width": 64}


def test_path_orbit_defaults_to_the_cornell_camera():
    body = path_body_from_args(parse_args(["path", "x", "--orbit", "2", "--out-dir", "d"]))
    assert body["poses"][0]["eye"] == pytest.approx([0, 0, 3.9])
    assert body["poses"][0]["target"] == [0, 0, 0]


def test_path_orbit_starts_from_the_scene_camera():
    scene = {"camera_poses": [{"eye": [1, 0, 3], "target": [1, 0, 2], "up": [0, 1, 0], "yfov": 0.5}]}
    body = path_body_from_args(parse_args(["path", "x", "--orbit", "4", "--out-dir", "d"]), scene)
    first = body["poses"][0]
    assert first["eye"] == pytest.approx([1, 0, 3]) and first["target"] == pytest.approx([1, 0, 0])
    assert first["yfov"] == 0.5


def test_path_keyframes_inline():
    a = parse_args(["path", "x", "--keyframes", '[{"eye":[0,0,3],"target":[0,0,0]}]', "--frames", "4",
                    "--out-dir", "d"])
    assert path_body_from_args(a) == {"keyframes": [{"eye": [0, 0, 3], "target": [0, 0, 0]}], "frames": 4}


def test_status_delete_scenes_health():
    assert parse_args(["status", "abc", "--json"]).json is True
    assert parse_args(["delete", "abc"]).id == "abc"
    assert parse_args(["scenes"]).command == "scenes"
    assert parse_args(["health"]).command == "health"


def test_png_size():
    header = b"\x89PNG\r\n\x1a\n" + b"\x00\x00\x00\rIHDR" + (64).to_bytes(4, "big") + (32).to_bytes(4, "big")
    assert png_size(header + b"\x08\x02") == (64, 32)
    assert png_size(b"v/1\x01 not a png at all") is None


def test_summarize_scene_mentions_what_matters():
    text = summarize_scene({"id": "abc", "status": "building", "progress": 0.42, "phase": "caustic photons",
                            "triangles": 10, "lights": [{"name": "l", "type": "area"}], "cameras": 1,
                            "effects": {"caustics": {"enabled": True, "reason": "glass"},
                                        "lights": {"area": True, "point": False}},
                            "warnings": ["texture ignored"]})
    assert "building 42% (caustic photons)" in text
    assert "caustics yes" in text and "texture ignored" in text and "lights" not in text.split("effects")[1]
    failed = summarize_scene({"id": "x", "status": "failed", "error": {"code": "invalid_scene", "message": "m"}})
    assert "failed: invalid_scene: m" in failed

"""Unit tests of photonmap_client.camera_path: no server needed."""

import json
import math

import pytest

from photonmap_client.camera_path import (format_from_filename, format_vec3, frame_filename,
                                          orbit_pivot, orbit_poses, orbit_start, parse_vec3,
                                          path_body_from_json)


def test_parse_vec3_accepts_spaces_and_negatives():
    assert parse_vec3("1, -2.5,3e-1") == (1.0, -2.5, 0.3)


@pytest.mark.parametrize("text", ["1,2", "1,2,3,4", "a,b,c", "", "1,,3", "nan,0,0", "inf,0,0"])
def test_parse_vec3_rejects(text):
    with pytest.raises(ValueError):
        parse_vec3(text)


def test_format_vec3_round_trips_without_spaces():
    assert format_vec3([0, 0.5, -3.9]) == "0,0.5,-3.9"
    assert parse_vec3(format_vec3((0.1, 1 / 3, 2.0))) == (0.1, 1 / 3, 2.0)
    with pytest.raises(ValueError):
        format_vec3([1, 2])


def _dist(a, b):
    return math.dist(a, b)


def test_orbit_keeps_distance_and_elevation_and_loops():
    eye, target = (1.0, 0.5, 3.0), (0.0, 0.2, 0.0)
    poses = orbit_poses(8, eye, target)
    assert len(poses) == 8
    r = _dist(eye, target)
    for p in poses:
        assert _dist(p["eye"], target) == pytest.approx(r)
        assert p["eye"][1] == pytest.approx(eye[1])
        assert p["target"] == list(target)
        assert p["up"] == [0.0, 1.0, 0.0]
    assert poses[0]["eye"] == pytest.approx(list(eye))
    # A full turn does not repeat the first pose: frame 4 of 8 is opposite.
    assert poses[4]["eye"][0] == pytest.approx(-eye[0])
    assert poses[4]["eye"][2] == pytest.approx(-eye[2])
    # Turning about +Y by a small positive angle moves +Z towards +X.
    assert orbit_poses(4, (0, 0, 1), (0, 0, 0))[1]["eye"] == pytest.approx([1.0, 0.0, 0.0], abs=1e-12)


def test_partial_orbit_includes_both_ends():
    poses = orbit_poses(3, (0, 0, 2), (0, 0, 0), degrees=90)
    assert poses[0]["eye"] == pytest.approx([0, 0, 2])
    assert poses[-1]["eye"] == pytest.approx([2, 0, 0], abs=1e-12)


def test_orbit_about_tilted_up_axis():
    poses = orbit_poses(4, (0, 0, 1), (0, 0, 0), up=(0, 0, 2))  # eye on the axis: stays put
    for p in poses:
        assert p["eye"] == pytest.approx([0, 0, 1])


@pytest.mark.parametrize("kwargs", [dict(frames=0), dict(frames=2, eye=(0, 0, 0)),
                                    dict(frames=2, yfov=0.0), dict(frames=2, up=(0, 0, 0))])
def test_orbit_rejects(kwargs):
    with pytest.raises(ValueError):
        orbit_poses(**kwargs)


KF = [{"eye": [0, 0, 3.9], "target": [0, 0, 0]}, {"eye": [1, 0, 3.7], "target": [0, 0, 0], "yfov": 0.7}]


def test_keyframes_list_gets_frame_count():
    assert path_body_from_json(json.dumps(KF)) == {"keyframes": KF, "frames": 2}
    assert path_body_from_json(json.dumps(KF), frames=24)["frames"] == 24


def test_keyframes_object_and_override():
    doc = json.dumps({"keyframes": KF, "frames": 10})
    assert path_body_from_json(doc)["frames"] == 10
    assert path_body_from_json(doc, frames=3)["frames"] == 3


def test_poses_pass_through():
    assert path_body_from_json(json.dumps({"poses": KF})) == {"poses": KF}


def test_keyframes_from_file(tmp_path):
    f = tmp_path / "kf.json"
    f.write_text(json.dumps({"keyframes": KF, "frames": 5}))
    assert path_body_from_json(str(f)) == {"keyframes": KF, "frames": 5}


@pytest.mark.parametrize("doc, fragment", [
    ("not json", "not valid JSON"),
    ("[]", "non-empty"),
    ('{"keyframes": [{"eye": [0,0,1]}]}', "missing 'target'"),
    ('[{"eye": [0,0], "target": [0,0,0]}]', "keyframes[0].eye"),
    ('[{"eye": [0,0,1], "target": [0,0,0], "fov": 1}]', "unknown key(s) fov"),
    ('{"keyframes": [{"eye": [0,0,1], "target": [0,0,0]}], "frames": 0}', "positive integer"),
    ('{"keyframes": [{"eye": [0,0,1], "target": [0,0,0]}], "poses": []}', "not both"),
    ('{"keyframes": [{"eye": [0,0,1], "target": [0,0,0]}], "speed": 2}', "unknown key(s) speed"),
    ('42', "expected a list"),
])
def test_bad_keyframes_are_reported(doc, fragment):
    with pytest.raises(ValueError) as e:
        path_body_from_json(doc)
    assert fragment in str(e.value)


def test_frame_filenames_sort_in_order():
    assert frame_filename(7, 24) == "frame_0007.png"
    assert frame_filename(0, 1, "exr") == "frame_0000.exr"
    assert frame_filename(12345, 20000) == "frame_12345.png"
    names = [frame_filename(i, 12000) for i in (2, 10, 100, 11999)]
    assert names == sorted(names)
    with pytest.raises(ValueError):
        frame_filename(24, 24)


def test_format_from_filename():
    assert format_from_filename("a/b.PNG") == "png"
    assert format_from_filename("x.exr") == "exr"
    with pytest.raises(ValueError):
        format_from_filename("x.jpg")


def test_orbit_pivot_is_the_view_ray_point_nearest_the_origin():
    assert orbit_pivot((0, 0, 3.9), (0, 0, 2.9)) == pytest.approx((0, 0, 0))
    assert orbit_pivot((2, 1, 4), (2, 1, 3)) == pytest.approx((2, 1, 0))
    # Looking away from the origin: the target itself.
    assert orbit_pivot((0, 0, 3), (0, 0, 4)) == (0.0, 0.0, 4.0)


def test_orbit_start_from_the_scene_camera_or_the_default():
    scene = {"camera_poses": [{"eye": [0, 0, 3.9], "target": [0, 0, 2.9], "up": [0, 1, 0], "yfov": 0.686}]}
    eye, pivot, yfov = orbit_start(scene)
    assert eye == (0, 0, 3.9) and pivot == pytest.approx((0, 0, 0)) and yfov == 0.686
    assert orbit_start({"cameras": 1}) == ((0.0, 0.0, 3.9), (0.0, 0.0, 0.0), 0.8)
    assert orbit_start(None)[0] == (0.0, 0.0, 3.9)

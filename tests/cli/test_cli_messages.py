"""What the CLI prints: the usage text, the --set field list, --quiet with a
camera path, and `info`'s warnings and materials on generated glTF files."""

from __future__ import annotations

import json
import re

from conftest import CORNELL, TINY


def test_usage_names_the_info_options_not_a_lights_argument(run):
    r = run("--help")
    assert r.returncode == 0, r.stderr
    assert "info SCENE [options]" in r.stdout and "[lights]" not in r.stdout, r.stdout
    assert "photonmap info --help" in r.stdout


def test_set_lists_each_field_once(run):
    text = " ".join(run("render", "--help").stdout.split())
    fields = re.search(r"--set KEY=VALUE .*?\(fields: ([^)]*)\)", text).group(1).split(", ")
    assert "seed" in fields and "caustic_radius" in fields and "global_photons" in fields, fields
    assert len(fields) == len(set(fields)), sorted(f for f in fields if fields.count(f) > 1)


def test_quiet_path_prints_nothing(run, tmp_path):
    keys = tmp_path / "keys.json"
    keys.write_text(json.dumps({"poses": [{"eye": [0, 0, 3.9], "target": [0, 0, 0]},
                                          {"eye": [0.2, 0, 3.9], "target": [0, 0, 0]}]}))
    r = run("render", CORNELL, "--path", keys, "--out", tmp_path / "p.exr", "--quiet", *TINY)
    assert r.returncode == 0, r.stderr
    assert r.stdout == "" and r.stderr == ""
    assert sorted(p.name for p in tmp_path.glob("p_*.exr")) == ["p_0000.exr", "p_0001.exr"]
    # Without --quiet: a line per frame.
    r = run("render", CORNELL, "--path", keys, "--out", tmp_path / "q.exr", *TINY)
    assert r.returncode == 0 and len(re.findall(r"^frame \d/2 ", r.stdout, re.M)) == 2, r.stdout

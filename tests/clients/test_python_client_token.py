"""The client's bearer token (Client(token=...), the CLI's --token-file and
$PHOTONMAP_TOKEN) against a real photonmapd started with --auth-tokens."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from conftest import REPO, running_photonmapd
from photonmap_client import Client, Unauthorized

TOKEN = "client-test-token-0123456789abcdef"
SRC = REPO / "clients" / "python" / "src"


@pytest.fixture(scope="module")
def auth_server(photonmapd_binary, tmp_path_factory):
    with running_photonmapd(photonmapd_binary, tmp_path_factory.mktemp("auth"), tokens={TOKEN: "alpha"}) as srv:
        yield srv


def test_the_token_is_sent_and_a_missing_or_wrong_one_is_typed(auth_server):
    with Client(auth_server.url, timeout=30, token=TOKEN) as c:
        assert isinstance(c.scenes(), list)
    for token in (None, "wrong-token-wrong-token-wrong"):
        with Client(auth_server.url, timeout=30, token=token) as c:
            with pytest.raises(Unauthorized) as e:
                c.scenes()
            assert e.value.status == 401
            assert TOKEN not in str(e.value)


def test_a_token_with_spaces_is_refused_before_any_request():
    for bad in ("", "two words", "line\nbreak"):
        with pytest.raises(ValueError, match="token"):
            Client("http://127.0.0.1:9", token=bad)


def run_cli(server, *args, env_token=None):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(SRC), os.environ.get("PYTHONPATH", "")]))
    env.pop("PHOTONMAP_TOKEN", None)
    if env_token is not None:
        env["PHOTONMAP_TOKEN"] = env_token
    return subprocess.run([sys.executable, "-m", "photonmap_client", "--server", server.url, *map(str, args)],
                          capture_output=True, text=True, timeout=60, env=env)


def test_cli_takes_the_token_from_a_file_or_the_environment(auth_server, tmp_path):
    no_token = run_cli(auth_server, "scenes")
    assert no_token.returncode == 1 and "unauthorized" in no_token.stderr
    assert run_cli(auth_server, "scenes", env_token=TOKEN).returncode == 0
    f = tmp_path / "token"
    f.write_text(TOKEN + "\n")
    r = run_cli(auth_server, "scenes", "--token-file", f)
    assert r.returncode == 0, r.stderr
    empty = tmp_path / "empty"
    empty.write_text("\n")
    r = run_cli(auth_server, "scenes", "--token-file", empty)
    assert r.returncode == 2 and "first line is empty" in r.stderr
    r = run_cli(auth_server, "scenes", "--token-file", tmp_path / "missing")
    assert r.returncode == 2 and "missing" in r.stderr

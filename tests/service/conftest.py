"""Fixtures of the service tests: the real photonmapd binary started on a free
127.0.0.1 port with a temporary data directory (photonmapd_process.py), the
shared Cornell box, and a per-test time limit.

photonmapd comes from $PHOTONMAPD (CTest sets it) or <repo>/build*/service/;
the CLI used for the determinism check from $PHOTONMAP_CLI or beside it.
"""

from __future__ import annotations

import signal
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

from gltf_inputs import load_gltf, to_bytes  # noqa: E402
from photonmapd_process import Photonmapd, find_cli, find_photonmapd, find_scene  # noqa: E402

# Small enough that the whole suite runs in a couple of minutes on two cores.
SMALL_PHOTONS = {"global_photons": 20_000, "caustic_photons": 50_000}
SMALL_FRAME = {"width": 64, "height": 64, "spp": 4}
DEFAULT_TIME_LIMIT = 120  # seconds per test


def pytest_configure(config):
    config.addinivalue_line("markers", "time_limit(seconds): fail the test after this many seconds")


@pytest.fixture(autouse=True)
def _time_limit(request):
    """Bounds every test: SIGALRM raises in the test's (main) thread."""
    marker = request.node.get_closest_marker("time_limit")
    seconds = int(marker.args[0]) if marker else DEFAULT_TIME_LIMIT

    def expired(signum, frame):
        raise TimeoutError(f"test exceeded its time limit of {seconds} s")

    previous = signal.signal(signal.SIGALRM, expired)
    signal.alarm(seconds)
    yield
    signal.alarm(0)
    signal.signal(signal.SIGALRM, previous)


@pytest.fixture(scope="session")
def binary() -> Path:
    b = find_photonmapd()
    if b is None or not b.is_file():
        pytest.skip("photonmapd not built: set $PHOTONMAPD or build <repo>/build-service")
    return b


@pytest.fixture(scope="session")
def cli(binary) -> Path:
    c = find_cli(binary)
    if c is None or not c.is_file():
        pytest.skip("the photonmap CLI was not found: set $PHOTONMAP_CLI")
    return c


@pytest.fixture(scope="session")
def cornell_path() -> Path:
    p = find_scene("cornell-glass")
    if p is None:
        pytest.skip("cornell-glass.gltf not found in scenes/ or /work/shared/scenes/")
    return p


@pytest.fixture(scope="session")
def cornell(cornell_path) -> dict:
    return load_gltf(cornell_path)


@pytest.fixture(scope="session")
def cornell_bytes(cornell_path) -> bytes:
    return cornell_path.read_bytes()


@pytest.fixture
def start_server(binary, tmp_path):
    """Factory: start_server(*flags, data_dir=None) -> a running Photonmapd,
    stopped (SIGTERM, exit status 0 asserted) when the test ends."""
    started: list[Photonmapd] = []

    def start(*args: str, data_dir: Path | None = None, wrapper: list[str] | None = None) -> Photonmapd:
        d = data_dir or tmp_path / f"data{len(started)}"
        srv = Photonmapd(binary, d, "--quiet", *args, log_dir=tmp_path, wrapper=wrapper).start()
        started.append(srv)
        return srv

    yield start
    for srv in started:
        if srv.proc and srv.proc.poll() is None:
            rc = srv.stop()
            assert rc == 0, f"photonmapd exited with {rc}\n{srv.log_tail()}"


@pytest.fixture(scope="session")
def server(binary, tmp_path_factory):
    """One photonmapd shared by the tests that only need a default server."""
    d = tmp_path_factory.mktemp("shared")
    srv = Photonmapd(binary, d / "data", "--quiet", log_dir=d).start()
    yield srv
    rc = srv.stop()
    assert rc == 0, f"photonmapd exited with {rc}\n{srv.log_tail()}"


@pytest.fixture(scope="session")
def cornell_id(server, cornell_bytes) -> str:
    """The Cornell box uploaded with small photon counts and built."""
    r = server.upload(cornell_bytes, SMALL_PHOTONS)
    assert r.status_code in (200, 202), r.text
    sid = r.json()["id"]
    server.wait_ready(sid)
    return sid


def assert_error(r, status: int, code: str | None = None, mentions: str | None = None) -> dict:
    """The response is `status` with the JSON error body of docs/api.md."""
    assert r.status_code == status, f"expected {status}, got {r.status_code}: {r.text[:400]}"
    assert r.headers.get("Content-Type", "").startswith("application/json"), r.headers
    body = r.json()
    assert set(body) == {"error"} and {"code", "message"} <= set(body["error"]), body
    assert isinstance(body["error"]["message"], str) and body["error"]["message"]
    if code:
        assert body["error"]["code"] == code, body
    if mentions:
        assert mentions in body["error"]["message"], body
    return body["error"]

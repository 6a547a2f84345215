"""Fixtures of the scale-out tests: a real HAProxy and three real photonmapd
on 127.0.0.1 sharing one data directory (cluster.py)."""

from __future__ import annotations

import shutil
import signal
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

from cluster import Cluster, find_photonmapd  # noqa: E402

SMALL_PHOTONS = {"global_photons": 5_000, "caustic_photons": 10_000}
SMALL_FRAME = {"width": 40, "height": 40, "spp": 2, "gather_rays": 2, "wait": 60}


@pytest.fixture(autouse=True)
def _time_limit():
    def expired(signum, frame):
        raise TimeoutError("scale-out test exceeded 150 s")

    previous = signal.signal(signal.SIGALRM, expired)
    signal.alarm(150)
    yield
    signal.alarm(0)
    signal.signal(signal.SIGALRM, previous)


@pytest.fixture(scope="session")
def binary() -> Path:
    if not shutil.which("haproxy"):
        pytest.skip("haproxy is not installed (scripts/install-deps.sh installs it)")
    b = find_photonmapd()
    if b is None or not b.is_file():
        pytest.skip("photonmapd not built: set $PHOTONMAPD")
    return b


@pytest.fixture(scope="session")
def cornell_bytes() -> bytes:
    repo = Path(__file__).resolve().parents[2]
    return (repo / "scenes" / "cornell-glass" / "cornell-glass.gltf").read_bytes()


@pytest.fixture
def cluster(binary, tmp_path):
    c = Cluster(binary, tmp_path, replicas=3)
    yield c
    c.close()


def upload(proxy, body: bytes, **params) -> str:
    r = proxy.post("/v1/scenes", data=body, params={**SMALL_PHOTONS, **params},
                   headers={"Content-Type": "model/gltf+json"})
    assert r.status_code in (200, 202), r.text
    return r.json()["id"]

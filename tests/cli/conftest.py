"""The CLI under test: $PHOTONMAP_CLI (CTest sets it) or the newest
<repo>/build*/libphotonmap/photonmap; tiny settings so every render is ~1 s."""

from __future__ import annotations

import glob
import os
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
SCENES = Path(os.environ.get("PHOTONMAP_SCENES", REPO / "scenes"))
CORNELL = SCENES / "cornell-glass" / "cornell-glass.gltf"
EMPTY = SCENES / "cornell-empty" / "cornell-empty.gltf"
TINY = ["--width", "32", "--height", "24", "--spp", "1", "--gather-rays", "2",
        "--global-photons", "5000", "--caustic-photons", "5000"]


def find_cli() -> Path | None:
    env = os.environ.get("PHOTONMAP_CLI")
    if env:
        return Path(env)
    found = glob.glob(str(REPO / "build*" / "libphotonmap" / "photonmap"))
    return Path(max(found, key=os.path.getmtime)) if found else None


@pytest.fixture(scope="session")
def cli() -> Path:
    p = find_cli()
    if p is None or not p.is_file():
        pytest.skip("photonmap CLI not built: set $PHOTONMAP_CLI or build <repo>/build")
    return p


@pytest.fixture(scope="session")
def run(cli):
    def go(*args, timeout: float = 120, **kw) -> subprocess.CompletedProcess:
        return subprocess.run([str(cli), *map(str, args)], capture_output=True, text=True, timeout=timeout,
                              stdin=subprocess.DEVNULL, **kw)
    return go

"""clients/python is an installable package: pip builds and installs it (no
network, no dependencies) and the photonmap-client entry point runs."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys

import pytest

from conftest import REPO


def test_pip_installs_the_package_and_entry_point(tmp_path):
    probe = subprocess.run([sys.executable, "-m", "pip", "--version"], capture_output=True, text=True)
    if probe.returncode != 0:
        pytest.skip(f"pip is not available for {sys.executable}")
    # Build from a copy so that no build/ or *.egg-info lands in the source tree.
    src = tmp_path / "src"
    shutil.copytree(REPO / "clients" / "python", src, ignore=shutil.ignore_patterns("build", "*.egg-info",
                                                                                 "__pycache__"))
    target = tmp_path / "site"
    r = subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "--no-build-isolation",
                        "--no-index", "--disable-pip-version-check", "--quiet", "--target", str(target), str(src)],
                       capture_output=True, text=True, timeout=240)
    log = r.stdout + r.stderr
    if r.returncode != 0 and "No module named" in log and "setuptools" in log:
        pytest.skip(f"setuptools is not installed for {sys.executable}")
    if r.returncode != 0 and "invalid command 'bdist_wheel'" in log:
        pytest.skip(f"the wheel package is not installed for {sys.executable} (offline build needs it)")
    assert r.returncode == 0, r.stdout + r.stderr
    assert (target / "photonmap_client" / "client.py").is_file()
    script = target / "bin" / "photonmap-client"
    assert script.is_file(), sorted(p.name for p in target.iterdir())
    env = dict(os.environ, PYTHONPATH=str(target))
    out = subprocess.run([sys.executable, str(script), "--version"], capture_output=True, text=True, env=env,
                         timeout=30)
    assert out.returncode == 0 and "photonmap-client 0.1.0" in out.stdout
    # Standard library only: every dependency the metadata names is of the optional [numpy] extra.
    meta = next(target.glob("photonmap_client-*.dist-info")) / "METADATA"
    requires = [line for line in meta.read_text().splitlines() if line.startswith("Requires-Dist")]
    assert requires and all(line.replace('"', "'").endswith("extra == 'numpy'") for line in requires), requires
    assert (target / "photonmap_client" / "py.typed").is_file()

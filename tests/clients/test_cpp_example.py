"""clients/cpp against the INSTALLED libphotonmap.

`cmake --install $PHOTONMAP_BUILD_DIR --prefix <tmp>`, then configure
clients/cpp as a separate project with -DCMAKE_PREFIX_PATH=<tmp>, build it,
run it on the Cornell box and check the PNG. PHOTONMAP_BUILD_DIR is set by
CTest; without it the newest <repo>/build*/ holding a built libphotonmap is
used.
"""

from __future__ import annotations

import glob
import os
import shutil
import subprocess
from pathlib import Path

import pytest

from conftest import REPO

EXAMPLE = REPO / "clients" / "cpp"


def find_build_dirs() -> tuple[list[Path], str]:
    """The build dir(s) to install from, and why there is none."""
    env = os.environ.get("PHOTONMAP_BUILD_DIR")
    if env:
        p = Path(env)
        if not (p / "cmake_install.cmake").is_file():
            return [], f"$PHOTONMAP_BUILD_DIR={env} is not a configured CMake build dir"
        if not (p / "libphotonmap" / "libphotonmap.so").exists():
            return [], f"{p}: libphotonmap not built yet"
        return [p], ""
    found = [Path(p).parents[1] for p in glob.glob(str(REPO / "build*" / "libphotonmap" / "libphotonmap.so"))]
    if found:
        return sorted(found, key=lambda p: (p / "libphotonmap" / "libphotonmap.so").stat().st_mtime,
                      reverse=True), ""
    return [], "no built libphotonmap: set $PHOTONMAP_BUILD_DIR or build <repo>/build*"


def run(cmd: list[str], **kw) -> subprocess.CompletedProcess:
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=300, **kw)
    assert r.returncode == 0, f"{' '.join(map(str, cmd))} failed ({r.returncode}):\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}"
    return r


@pytest.fixture(scope="module")
def installed_prefix(tmp_path_factory) -> Path:
    builds, why = find_build_dirs()
    if not builds:
        pytest.skip(why)
    if shutil.which("cmake") is None:
        pytest.skip("cmake not found")
    # Without $PHOTONMAP_BUILD_DIR, the newest build dir whose install works
    # (`cmake --install` needs every target of that dir built).
    failures = []
    for build in builds:
        prefix = tmp_path_factory.mktemp("photonmap-prefix")
        r = subprocess.run(["cmake", "--install", str(build), "--prefix", str(prefix)], capture_output=True,
                           text=True, timeout=300)
        if r.returncode == 0:
            return prefix
        failures.append(f"cmake --install {build} failed ({r.returncode}):\n{r.stdout[-2000:]}\n{r.stderr[-2000:]}")
    pytest.fail("\n\n".join(failures))


def test_install_tree_is_a_cmake_package(installed_prefix):
    cfg = list(installed_prefix.glob("lib*/cmake/photonmap/photonmapConfig.cmake"))
    assert cfg, f"no photonmapConfig.cmake under {installed_prefix}"
    assert (installed_prefix / "include" / "photonmap" / "photonmap.hpp").is_file()
    # The package must not point back into the source or build tree.
    for f in cfg[0].parent.glob("*.cmake"):
        assert str(REPO) not in f.read_text(), f"{f} refers to {REPO}"


def test_example_builds_against_install_and_renders(installed_prefix, scene_path, tmp_path):
    build = tmp_path / "example-build"
    gen = ["-G", "Ninja"] if shutil.which("ninja") else []
    run(["cmake", "-S", str(EXAMPLE), "-B", str(build), *gen, "-DCMAKE_BUILD_TYPE=Release",
         f"-DCMAKE_PREFIX_PATH={installed_prefix}"])
    cache = (build / "CMakeCache.txt").read_text()
    assert f"photonmap_DIR:PATH={installed_prefix}" in cache, "find_package(photonmap) did not use the install"
    run(["cmake", "--build", str(build), "-j2"])
    # Headers come from the prefix, never from libphotonmap/include.
    build_files = "".join(p.read_text(errors="replace") for p in build.glob("*.ninja")) or \
        "".join(p.read_text(errors="replace") for p in build.rglob("flags.make"))
    assert str(REPO / "libphotonmap") not in build_files

    exe = build / "example"
    out = tmp_path / "cornell.png"
    env = dict(os.environ)
    libdirs = [str(p) for p in installed_prefix.glob("lib*") if p.is_dir()]
    env["LD_LIBRARY_PATH"] = os.pathsep.join(libdirs + [env.get("LD_LIBRARY_PATH", "")]).rstrip(os.pathsep)
    r = run([str(exe), str(scene_path), str(out)], env=env)
    assert "wrote 64x64" in r.stdout
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    assert int.from_bytes(data[16:20], "big") == 64 and int.from_bytes(data[20:24], "big") == 64

    # Bad input is a typed error with a message, exit status 1, not a crash.
    bad = subprocess.run([str(exe), str(tmp_path / "missing.gltf"), str(tmp_path / "x.png")],
                         capture_output=True, text=True, env=env, timeout=60)
    assert bad.returncode == 1 and "error:" in bad.stderr


def clean_env() -> dict:
    """The environment without LD_LIBRARY_PATH: installed programs must find
    libphotonmap.so through their RPATH ($ORIGIN/../lib)."""
    env = {k: v for k, v in os.environ.items() if k != "LD_LIBRARY_PATH"}
    return env


def test_installed_cli_starts_without_ld_library_path(installed_prefix, scene_path, tmp_path):
    exe = installed_prefix / "bin" / "photonmap"
    r = run([str(exe), "--version"], env=clean_env())
    assert r.stdout.startswith("photonmap "), r.stdout
    out = tmp_path / "tiny.exr"
    run([str(exe), "render", str(scene_path), "--out", str(out), "--no-png", "--width", "16", "--height", "16",
         "--spp", "1", "--global-photons", "2000", "--caustic-photons", "2000", "--quiet"], env=clean_env())
    assert out.stat().st_size > 0


def test_installed_photonmapd_serves_the_installed_viewer(installed_prefix, tmp_path):
    from conftest import Photonmapd
    import urllib.request
    exe = installed_prefix / "bin" / "photonmapd"
    r = run([str(exe), "--version"], env=clean_env())
    assert r.stdout.startswith("photonmapd "), r.stdout
    web = installed_prefix / "share" / "photonmap" / "web"
    assert (web / "index.html").is_file() and (web / "app.js").is_file()
    # Mark the installed copy so the page served must be it, not the source tree's.
    (web / "index.html").write_text((web / "index.html").read_text() + "<!-- installed-copy -->\n")
    saved = os.environ.pop("LD_LIBRARY_PATH", None)
    try:
        srv = Photonmapd(exe, tmp_path / "data").start()
    finally:
        if saved is not None:
            os.environ["LD_LIBRARY_PATH"] = saved
    try:
        with urllib.request.urlopen(srv.url + "/", timeout=10) as resp:
            assert "installed-copy" in resp.read().decode()
    finally:
        srv.stop()

"""Shared fixtures of the client tests: the package on sys.path, the scene, and
a real photonmapd started on a free 127.0.0.1 port with a temporary data dir.

photonmapd is found through $PHOTONMAPD (CTest sets it) or as
<repo>/build*/service/photonmapd (newest first); without it the tests that
need it are skipped with the reason.
"""

from __future__ import annotations

import contextlib
import glob
import os
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "clients" / "python" / "src"))

# Small settings so that the whole client suite stays well under two minutes.
SMALL_PHOTONS = {"global_photons": 20_000, "caustic_photons": 50_000}
SMALL_FRAME = {"width": 64, "height": 64, "spp": 1, "gather_rays": 8}


def find_scene() -> Path | None:
    for p in (REPO / "scenes" / "cornell-glass" / "cornell-glass.gltf",
              Path("/work/shared/scenes/cornell-glass/cornell-glass.gltf")):
        if p.is_file():
            return p
    return None


def find_photonmapd() -> tuple[Path | None, str]:
    """(binary, why not) — the binary to test, or None and the reason."""
    env = os.environ.get("PHOTONMAPD")
    if env:
        p = Path(env)
        if p.is_file() and os.access(p, os.X_OK):
            return p, ""
        return None, f"$PHOTONMAPD={env} is not an executable file"
    found = [Path(p) for p in glob.glob(str(REPO / "build*" / "service" / "photonmapd"))
             if os.access(p, os.X_OK)]
    if found:
        return max(found, key=lambda p: p.stat().st_mtime), ""
    return None, (f"photonmapd not built: set $PHOTONMAPD or build {REPO}/build*/service/photonmapd "
                  "(cmake --build <dir> --target photonmapd)")


def make_glb(gltf: Path, out: Path) -> Path:
    """The same scene as a GLB: the glTF JSON in the JSON chunk (its buffers
    stay data: URIs, which is valid GLB), so clients' binary path is tested."""
    import struct
    doc = gltf.read_bytes()
    doc += b" " * (-len(doc) % 4)  # chunks are 4-byte aligned, JSON padded with spaces
    out.write_bytes(struct.pack("<4sII", b"glTF", 2, 12 + 8 + len(doc)) + struct.pack("<I4s", len(doc), b"JSON") + doc)
    return out


def find_browser() -> tuple[str | None, str | None]:
    """(chromium, chromedriver) paths, either None when not installed."""
    import shutil
    chrome = next((p for p in (os.environ.get("CHROME_BIN"), shutil.which("chromium"),
                               shutil.which("chromium-browser"), shutil.which("google-chrome")) if p), None)
    driver = next((p for p in (os.environ.get("CHROMEDRIVER"), shutil.which("chromedriver"),
                               "/usr/lib/chromium/chromedriver") if p and os.path.exists(p)), None)
    return chrome, driver


def start_chromium(url: str):
    """A headless Chromium (Selenium) showing url; skips the test with the reason
    when selenium, chromium or chromedriver is missing or does not start."""
    pytest.importorskip("selenium", reason="python3-selenium not installed (apt-get install python3-selenium)")
    from selenium import webdriver
    from selenium.common.exceptions import WebDriverException
    from selenium.webdriver.chrome.service import Service as ChromeService
    chrome, driver_path = find_browser()
    if chrome is None or driver_path is None:
        pytest.skip("chromium and chromium-driver not installed (apt-get install chromium chromium-driver)")
    opts = webdriver.ChromeOptions()
    opts.binary_location = chrome
    for arg in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage", "--disable-gpu",
                "--window-size=1280,1000", "--disable-extensions", "--no-first-run"):
        opts.add_argument(arg)
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    try:
        # An explicit driver path: Selenium Manager must not try the network.
        d = webdriver.Chrome(service=ChromeService(executable_path=driver_path), options=opts)
    except WebDriverException as e:
        pytest.skip(f"chromium did not start: {e.msg}")
    d.set_page_load_timeout(30)
    d.set_script_timeout(30)
    d.get(url)
    return d


def wait_in_browser(driver, condition, timeout: float, what: str, shown=(("error box", "error"),)):
    """condition(driver) polled every 0.1 s until it is truthy (returned), or
    the test fails naming what it waited for, the text of the `shown`
    elements ((label, element id) pairs) and the last browser console lines."""
    from selenium.common.exceptions import TimeoutException
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import WebDriverWait
    try:
        return WebDriverWait(driver, timeout, poll_frequency=0.1).until(lambda d: condition(d))
    except TimeoutException:
        texts = ", ".join(f"{label} {driver.find_element(By.ID, eid).text!r}" for label, eid in shown)
        logs = [e["message"] for e in driver.get_log("browser")][-10:]
        pytest.fail(f"timed out after {timeout} s waiting for {what}; {texts}, console {logs}")


def free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Photonmapd:
    """A photonmapd process on 127.0.0.1 owned by the test session."""

    def __init__(self, binary: Path, data_dir: Path, web_dir: Path | None = None,
                 extra_args: list[str] | None = None):
        self.binary = binary
        self.data_dir = data_dir
        self.web_dir = web_dir
        self.extra_args = extra_args or []
        self.proc: subprocess.Popen | None = None
        self.port = 0
        self.log_path = data_dir.parent / f"photonmapd-{data_dir.name}.log"

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.port}"

    def log_tail(self, n: int = 40) -> str:
        try:
            return "\n".join(self.log_path.read_text(errors="replace").splitlines()[-n:])
        except OSError:
            return "(no log)"

    def start(self, timeout: float = 30.0) -> "Photonmapd":
        last_error = ""
        # A port picked free can be taken before the server binds it: retry.
        for _attempt in range(3):
            self.port = free_port()
            args = [str(self.binary), "--host", "127.0.0.1", "--port", str(self.port),
                    "--data-dir", str(self.data_dir)]
            if self.web_dir is not None:
                args += ["--web-dir", str(self.web_dir)]
            args += self.extra_args
            log = open(self.log_path, "ab")
            self.proc = subprocess.Popen(args, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
            log.close()
            deadline = time.monotonic() + timeout
            while time.monotonic() < deadline:
                if self.proc.poll() is not None:
                    last_error = f"exited with {self.proc.returncode}"
                    break
                try:
                    with urllib.request.urlopen(self.url + "/healthz", timeout=2) as r:
                        if r.status == 200:
                            return self
                except (urllib.error.URLError, OSError):
                    time.sleep(0.1)
            else:
                last_error = f"no answer on /healthz within {timeout:.0f} s"
                self.stop()
        raise RuntimeError(f"photonmapd did not start ({last_error}): {' '.join(args)}\n{self.log_tail()}")

    def stop(self) -> None:
        if self.proc is None or self.proc.poll() is not None:
            return
        self.proc.terminate()
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait(timeout=10)


@contextlib.contextmanager
def running_photonmapd(binary: Path, root: Path, web_dir: Path | None = None,
                       tokens: dict[str, str] | None = None):
    """A started photonmapd with its data dir in root/data, stopped on exit.
    tokens ({token: tenant}) go to root/tokens.txt and --auth-tokens;
    web_dir is served at / (--web-dir)."""
    data = root / "data"
    data.mkdir()
    extra: list[str] = []
    if tokens:
        (root / "tokens.txt").write_text("".join(f"{t} {tenant}\n" for t, tenant in tokens.items()))
        extra = ["--auth-tokens", str(root / "tokens.txt")]
    srv = Photonmapd(binary, data, web_dir=web_dir, extra_args=extra).start()
    try:
        yield srv
    finally:
        srv.stop()


@pytest.fixture(scope="session")
def scene_path() -> Path:
    p = find_scene()
    if p is None:
        pytest.skip("cornell-glass.gltf not found in scenes/ or /work/shared/scenes/")
    return p


@pytest.fixture(scope="session")
def photonmapd_binary() -> Path:
    binary, why = find_photonmapd()
    if binary is None:
        pytest.skip(why)
    return binary


@pytest.fixture(scope="session")
def server(photonmapd_binary, tmp_path_factory):
    with running_photonmapd(photonmapd_binary, tmp_path_factory.mktemp("photonmapd")) as srv:
        yield srv


@pytest.fixture(scope="session")
def client(server):
    from photonmap_client import Client
    return Client(server.url, timeout=60)


@pytest.fixture(scope="session")
def ready_scene(client, scene_path) -> dict:
    """The Cornell box uploaded with small settings, maps built."""
    up = client.upload_scene(scene_path, **SMALL_PHOTONS)
    return client.wait_ready(up.id, timeout=90)


# -- CTest: report "skipped" (exit 77) when nothing ran ------------------------------------
_counts = {"passed": 0, "skipped": 0, "failed": 0}


def pytest_runtest_logreport(report):
    if report.when == "call" and report.passed:
        _counts["passed"] += 1
    elif report.skipped:
        _counts["skipped"] += 1
    elif report.failed:
        _counts["failed"] += 1


def pytest_sessionfinish(session, exitstatus):
    # CTest sets PHOTONMAP_SKIP_RC (and SKIP_RETURN_CODE) so that a suite that
    # could only skip shows as "Not Run" instead of passing silently.
    code = os.environ.get("PHOTONMAP_SKIP_RC")
    if code and exitstatus == 0 and _counts["passed"] == 0 and _counts["skipped"] > 0 and not _counts["failed"]:
        session.exitstatus = int(code)


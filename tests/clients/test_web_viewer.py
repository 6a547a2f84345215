"""The web viewer (clients/web) in a real headless Chromium, driven by Selenium,
against a real photonmapd serving the page with --web-dir clients/web.

The tests are the steps of one browser session and run in file order.
Skips (with the reason) when selenium, chromium/chromedriver or photonmapd is
missing. Every wait is bounded. Set PHOTONMAP_WEB_TEST_URL to drive a server
that is already running instead of starting one.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import pytest

from conftest import REPO, SMALL_PHOTONS, make_glb, running_photonmapd, start_chromium, wait_in_browser

selenium = pytest.importorskip("selenium", reason="python3-selenium not installed (apt-get install python3-selenium)")
from selenium.common.exceptions import TimeoutException  # noqa: E402
from selenium.webdriver.common.action_chains import ActionChains  # noqa: E402
from selenium.webdriver.common.actions.wheel_input import ScrollOrigin  # noqa: E402
from selenium.webdriver.common.by import By  # noqa: E402
from selenium.webdriver.common.keys import Keys  # noqa: E402
from selenium.webdriver.support.ui import Select, WebDriverWait  # noqa: E402

WEB_DIR = REPO / "clients" / "web"
BUILD_TIMEOUT = 90   # seconds for the small Cornell build (a few seconds on 2 cores)
FRAME_TIMEOUT = 45   # seconds for one 64x64 frame, however busy the machine


@pytest.fixture(scope="module")
def web_server(request, tmp_path_factory):
    url = os.environ.get("PHOTONMAP_WEB_TEST_URL")
    if url:  # a server already running: no photonmapd binary needed
        yield url.rstrip("/")
        return
    binary = request.getfixturevalue("photonmapd_binary")
    with running_photonmapd(binary, tmp_path_factory.mktemp("photonmapd-web"), web_dir=WEB_DIR) as srv:
        yield srv.url


@pytest.fixture(scope="module")
def browser(web_server):
    d = start_chromium(web_server + "/")
    yield d
    d.quit()


def wait(driver, condition, timeout: float, what: str):
    return wait_in_browser(driver, condition, timeout, what,
                           shown=(("build status", "build-status"), ("error box", "error")))


def seq(driver) -> int:
    return int(driver.find_element(By.ID, "frame").get_attribute("data-seq") or 0)


def natural_width(driver) -> int:
    return driver.execute_script("return document.getElementById('frame').naturalWidth")


def frame_url(driver) -> str:
    return driver.execute_script("return window.photonmapViewer.state.lastUrl") or ""


def set_value(driver, element_id: str, value) -> None:
    el = driver.find_element(By.ID, element_id)
    el.clear()
    el.send_keys(str(value))


def severe_console_errors(driver) -> list[str]:
    return [e["message"] for e in driver.get_log("browser") if e["level"] == "SEVERE"
            and "favicon" not in e["message"]]


def test_page_loads_and_sees_the_server(browser):
    assert browser.title == "photonmap viewer"
    wait(browser, lambda d: d.find_element(By.ID, "server-health").text == "server ok", 10, "GET /healthz")
    assert browser.find_element(By.ID, "upload").get_attribute("disabled") is not None
    assert severe_console_errors(browser) == []


def test_upload_through_file_input_builds_and_shows_a_frame(browser, scene_path):
    set_value(browser, "global-photons", SMALL_PHOTONS["global_photons"])
    set_value(browser, "caustic-photons", SMALL_PHOTONS["caustic_photons"])
    set_value(browser, "width", 64)
    set_value(browser, "height", 64)
    set_value(browser, "spp", 1)
    browser.find_element(By.ID, "scene-file").send_keys(str(scene_path))
    upload = browser.find_element(By.ID, "upload")
    wait(browser, lambda d: upload.is_enabled(), 5, "the upload button to enable")
    upload.click()
    status = browser.find_element(By.ID, "build-status")
    wait(browser, lambda d: status.get_attribute("data-status") in ("ready", "failed"), BUILD_TIMEOUT, "the build")
    assert status.get_attribute("data-status") == "ready", status.text
    assert float(browser.find_element(By.ID, "build-progress").get_attribute("value")) == 1.0

    wait(browser, lambda d: seq(d) >= 1 and natural_width(d) > 0, FRAME_TIMEOUT, "the first frame")
    assert natural_width(browser) == 64
    # The pose came from the glTF's camera: eye/target requests from the start.
    assert "eye=" in frame_url(browser) and "layer=combined" in frame_url(browser)
    assert browser.find_element(By.ID, "cache").text in ("hit", "miss")
    assert browser.find_element(By.ID, "timing").text not in ("", "–")
    # The scene is now in the list, selected.
    assert Select(browser.find_element(By.ID, "scene-select")).first_selected_option.get_attribute("value")
    # Cornell-glass calls for every layer but emission may be absent; caustics are there.
    assert browser.find_element(By.CSS_SELECTOR, '#layers button[data-layer="caustic"]').is_enabled()
    # The scene info names the enabled effects, described by the server's effect table.
    effects = browser.execute_script(
        "const dt = [...document.querySelectorAll('#scene-info dt')].find((d) => d.textContent === 'effects');"
        "return dt ? [dt.nextElementSibling.textContent, dt.nextElementSibling.title] : null")
    assert effects and "caustics" in effects[0].split(", "), effects
    assert "caustics: a specular or transmissive surface" in effects[1], effects
    assert severe_console_errors(browser) == []


def test_layer_switch_fetches_that_layer(browser):
    before = seq(browser)
    button = browser.find_element(By.CSS_SELECTOR, '#layers button[data-layer="caustic"]')
    button.click()
    wait(browser, lambda d: seq(d) > before, FRAME_TIMEOUT, "the caustic frame")
    img = browser.find_element(By.ID, "frame")
    assert img.get_attribute("data-layer") == "caustic"
    assert "layer=caustic" in frame_url(browser)
    assert button.get_attribute("aria-pressed") == "true"
    # And back, for the orbit tests.
    before = seq(browser)
    browser.find_element(By.CSS_SELECTOR, '#layers button[data-layer="combined"]').click()
    wait(browser, lambda d: seq(d) > before and d.find_element(By.ID, "frame").get_attribute("data-layer") == "combined",
         FRAME_TIMEOUT, "the combined frame")


def _eye(driver) -> list[float]:
    return [float(c) for c in driver.find_element(By.ID, "camera-readout").get_attribute("data-eye").split(",")]


def test_drag_orbits_the_camera(browser):
    eye_before = _eye(browser)
    url_before = frame_url(browser)
    before = seq(browser)
    viewport = browser.find_element(By.ID, "viewport")
    ActionChains(browser).move_to_element(viewport).click_and_hold().move_by_offset(40, 0) \
        .move_by_offset(40, 10).release().perform()
    # A new full-size frame at the new pose (previews while dragging are half size).
    wait(browser, lambda d: seq(d) > before and frame_url(d) != url_before and "width=64" in frame_url(d)
         and natural_width(d) == 64, FRAME_TIMEOUT, "the frame after the drag")
    eye_after = _eye(browser)
    assert eye_after != eye_before
    target = [0.0, 0.0, 0.0]
    # Orbiting keeps the distance to the target.
    assert math.dist(eye_after, target) == pytest.approx(math.dist(eye_before, target), rel=1e-3)
    assert "eye=" in frame_url(browser) and "up=0,1,0" in frame_url(browser)


def test_wheel_zooms(browser):
    eye_before = _eye(browser)
    before = seq(browser)
    viewport = browser.find_element(By.ID, "viewport")
    ActionChains(browser).scroll_from_origin(ScrollOrigin.from_element(viewport), 0, 200).perform()
    wait(browser, lambda d: seq(d) > before and _eye(d) != eye_before and natural_width(d) == 64,
         FRAME_TIMEOUT, "the frame after zooming")
    assert math.dist(_eye(browser), [0, 0, 0]) > math.dist(eye_before, [0, 0, 0])  # wheel down: out


def test_pick_an_uploaded_scene_disables_absent_layers(browser, web_server):
    from photonmap_client import Client
    empty = REPO / "scenes" / "cornell-empty" / "cornell-empty.gltf"
    if not empty.exists():
        empty = Path("/work/shared/scenes/cornell-empty/cornell-empty.gltf")
    if not empty.exists():
        pytest.skip("cornell-empty.gltf not found")
    client = Client(web_server, timeout=60)
    up = client.upload_scene(empty, **SMALL_PHOTONS)
    client.wait_ready(up.id, timeout=BUILD_TIMEOUT)

    browser.find_element(By.ID, "refresh-scenes").click()
    select = browser.find_element(By.ID, "scene-select")
    # Read in one script: the list is rebuilt while polling, so option elements go stale.
    wait(browser, lambda d: up.id in d.execute_script(
        "return Array.from(document.querySelectorAll('#scene-select option'), (o) => o.value)"), 10,
         "the scene list to show the new scene")
    before = seq(browser)
    Select(select).select_by_value(up.id)
    wait(browser, lambda d: d.find_element(By.ID, "build-status").get_attribute("data-status") == "ready", 20,
         "the picked scene's status")
    wait(browser, lambda d: seq(d) > before and natural_width(d) > 0, FRAME_TIMEOUT, "the picked scene's frame")
    # No glass or mirror: no caustic map, no specular layer.
    assert not browser.find_element(By.CSS_SELECTOR, '#layers button[data-layer="caustic"]').is_enabled()
    assert browser.find_element(By.CSS_SELECTOR, '#layers button[data-layer="combined"]').is_enabled()
    assert up.id in frame_url(browser)
    # Uploaded elsewhere: the start pose is the server's camera 0 where it lists one.
    if client.scene(up.id).get("camera_poses"):
        assert "eye=" in frame_url(browser)
    else:
        assert "camera=0" in frame_url(browser)


def test_glb_upload_reads_the_camera_from_the_binary_container(browser, scene_path, tmp_path):
    glb = make_glb(scene_path, tmp_path / "cornell-glass.glb")
    browser.find_element(By.ID, "scene-file").send_keys(str(glb))
    before = seq(browser)
    browser.find_element(By.ID, "upload").click()
    wait(browser, lambda d: seq(d) > before and "eye=0,0,3.9&target=0,0,0" in frame_url(d), BUILD_TIMEOUT + FRAME_TIMEOUT,
         "the GLB scene's first frame")
    assert browser.find_element(By.ID, "build-status").get_attribute("data-status") == "ready"
    assert severe_console_errors(browser) == []


def test_favicon_and_scene_names_in_the_picker(browser, web_server):
    import urllib.request
    href = browser.execute_script("return document.querySelector('link[rel=icon]').href")
    with urllib.request.urlopen(href, timeout=10) as r:
        assert r.status == 200 and b"<svg" in r.read()
    select = Select(browser.find_element(By.ID, "scene-select"))
    labels = [o.text for o in select.options]
    # Uploaded from this browser (file names) and by the client (its file name).
    assert any(t.startswith("cornell-glass.glb ·") for t in labels), labels
    assert any(t.startswith("cornell-glass.gltf ·") for t in labels), labels
    assert any(t.startswith("cornell-empty.gltf ·") for t in labels), labels
    assert select.first_selected_option.text.startswith("cornell-glass.glb")


def _set_range(driver, element_id, value):
    driver.execute_script("const e = document.getElementById(arguments[0]); e.value = arguments[1];"
                          "e.dispatchEvent(new Event('input')); e.dispatchEvent(new Event('change'));",
                          element_id, str(value))


def test_exposure_slider_and_filmic_curve(browser):
    before = seq(browser)
    _set_range(browser, "exposure", 1)
    assert browser.find_element(By.ID, "exposure-value").text == "1 EV"
    wait(browser, lambda d: seq(d) > before and "exposure=2" in frame_url(d), FRAME_TIMEOUT, "the brighter frame")
    before = seq(browser)
    browser.find_element(By.ID, "filmic").click()
    wait(browser, lambda d: seq(d) > before and "tonemap=aces" in frame_url(d), FRAME_TIMEOUT, "the filmic frame")
    browser.find_element(By.ID, "filmic").click()
    _set_range(browser, "exposure", 0)
    wait(browser, lambda d: "exposure=" not in frame_url(d) and "tonemap=" not in frame_url(d), FRAME_TIMEOUT,
         "the frame back at 0 EV")


def test_progressive_refinement_quick_frame_then_full(browser):
    def shown(d):
        return d.execute_script("return window.__shown")

    def wait_shown(cond, what):
        try:
            WebDriverWait(browser, 2 * FRAME_TIMEOUT, poll_frequency=0.1).until(lambda d: cond(shown(d)))
        except TimeoutException:
            pytest.fail(f"timed out waiting for {what}; frames shown {shown(browser)}")

    # Record every frame shown: its stage and the request it answers.
    browser.execute_script("""
        window.__shown = [];
        const img = document.getElementById('frame');
        new MutationObserver(() => window.__shown.push([img.dataset.stage, img.dataset.url]))
          .observe(img, {attributes: true, attributeFilter: ['data-seq']});""")
    _set_range(browser, "spp", 4)  # (the 1-spp frame of this view is on screen already)
    wait_shown(lambda s: any(st == "full" and "spp=4" in u for st, u in s), "the 4-spp frame")
    # A new view (another layer): first a quick 1-spp frame, then the full 4-spp one.
    browser.execute_script("window.__shown = []")
    browser.find_element(By.CSS_SELECTOR, '#layers button[data-layer="direct"]').click()
    wait_shown(lambda s: any(st == "full" and "layer=direct" in u for st, u in s), "the full direct frame")
    stages = shown(browser)
    assert stages[0][0] == "quick" and "spp=1" in stages[0][1] and "layer=direct" in stages[0][1], stages
    assert "width=64" in stages[0][1]  # full size, fewer samples
    assert stages[-1][0] == "full" and "spp=4" in stages[-1][1], stages
    assert browser.find_element(By.ID, "frame").get_attribute("data-stage") == "full"
    browser.find_element(By.CSS_SELECTOR, '#layers button[data-layer="combined"]').click()
    wait_shown(lambda s: any(st == "full" and "layer=combined" in u for st, u in s), "the full combined frame")


def test_download_links_give_png_and_exr(browser):
    png = browser.find_element(By.ID, "download-png")
    exr = browser.find_element(By.ID, "download-exr")
    assert "disabled" not in png.get_attribute("class")
    assert png.get_attribute("download").endswith(".png") and exr.get_attribute("download").endswith(".exr")
    assert "format=exr" in exr.get_attribute("href") and "format=" not in png.get_attribute("href")
    # Fetch both as the browser would.
    got = browser.execute_async_script("""
        const done = arguments[arguments.length - 1];
        Promise.all(['download-png', 'download-exr'].map(async (id) => {
          const r = await fetch(document.getElementById(id).href);
          const b = new Uint8Array(await r.arrayBuffer());
          return [r.status, r.headers.get('Content-Type'), Array.from(b.slice(0, 4))];
        })).then(done, (e) => done(String(e)));""")
    assert got[0][0] == 200 and got[0][1] == "image/png" and got[0][2] == [0x89, 0x50, 0x4E, 0x47], got
    assert got[1][0] == 200 and "exr" in got[1][1] and got[1][2] == [0x76, 0x2F, 0x31, 0x01], got


def test_bad_upload_shows_the_server_error(browser, tmp_path):
    browser.set_window_size(1200, 800)
    assert browser.find_element(By.ID, "frame").get_attribute("src")  # a frame is on screen
    bogus = tmp_path / "notes.txt"
    bogus.write_text("not a scene")
    browser.find_element(By.ID, "scene-file").send_keys(str(bogus))
    browser.find_element(By.ID, "upload").click()
    box = browser.find_element(By.ID, "error")
    wait(browser, lambda d: box.is_displayed() and box.text, 15, "the error box")
    assert box.get_attribute("data-code") == "unsupported_media_type", box.text
    # In view at 1200x800 without scrolling.
    top, bottom, inner = browser.execute_script(
        "const r = document.getElementById('error').getBoundingClientRect(); return [r.top, r.bottom, innerHeight];")
    assert 0 <= top and bottom <= inner, (top, bottom, inner)
    # The previous scene's image and info are gone.
    assert not browser.find_element(By.ID, "frame").get_attribute("src")
    assert browser.find_element(By.ID, "placeholder").is_displayed()
    assert browser.find_element(By.ID, "scene-info").text == ""
    assert "disabled" in browser.find_element(By.ID, "download-png").get_attribute("class")


def test_layers_come_from_the_servers_plan(browser):
    layers = browser.execute_script("return window.photonmapViewer.LAYERS")
    assert len(layers) > 1  # the server's table, learnt from a scene resource
    available = browser.execute_script(
        "return window.photonmapViewer.availableLayers({layers: arguments[0], planned_layers: ['combined', 'direct']})",
        layers)
    assert available["direct"] and available["combined"]
    assert not any(available[name] for name in available if name not in ("combined", "direct")), available
    # Effects alone (no plan listed) are not re-derived into layers: only combined is offered.
    everything = {k: {"enabled": True} for k in ("light_reaches_scene", "specular", "caustics", "diffuse", "emission")}
    assert browser.execute_script(
        "return window.photonmapViewer.availableLayers({layers: arguments[0], effects: arguments[1], status: 'ready'})",
        layers, everything) is None


def _empty_box() -> Path:
    empty = REPO / "scenes" / "cornell-empty" / "cornell-empty.gltf"
    if not empty.exists():
        empty = Path("/work/shared/scenes/cornell-empty/cornell-empty.gltf")
    if not empty.exists():
        pytest.skip("cornell-empty.gltf not found")
    return empty


def test_a_bad_environment_radiance_is_refused_before_uploading(browser):
    env_on = browser.find_element(By.ID, "environment-on")
    assert not env_on.is_selected() and not browser.find_element(By.ID, "environment").is_enabled()
    env_on.click()
    set_value(browser, "environment", "bright")
    browser.find_element(By.ID, "scene-file").send_keys(str(_empty_box()))
    browser.find_element(By.ID, "upload").click()
    box = browser.find_element(By.ID, "error")
    wait(browser, lambda d: box.is_displayed() and "environment radiance" in box.text, 10, "the radiance error")
    env_on.click()  # off again


def test_light_switches_and_quality_preset_shape_upload_and_frames(browser, web_server):
    from photonmap_client import Client
    browser.get_log("browser")  # drop the bad uploads' expected 4xx lines
    Select(browser.find_element(By.ID, "quality")).select_by_value("preview")
    for preset_decides in ("global-photons", "caustic-photons", "spp"):
        assert not browser.find_element(By.ID, preset_decides).is_enabled(), preset_decides
    browser.find_element(By.ID, "environment-on").click()
    set_value(browser, "environment", "0.5")
    browser.find_element(By.ID, "default-light").click()  # off
    browser.find_element(By.ID, "scene-file").send_keys(str(_empty_box()))
    before = seq(browser)
    browser.find_element(By.ID, "upload").click()
    wait(browser, lambda d: seq(d) > before and "quality=preview" in frame_url(d), BUILD_TIMEOUT + 2 * FRAME_TIMEOUT,
         "the preset's full frame")
    url = frame_url(browser)
    assert "spp=" not in url, url  # the preset decides the samples of the full frame
    sid = browser.execute_script("return window.photonmapViewer.state.sceneId")
    scene = Client(web_server, timeout=60).scene(sid)
    assert scene["lighting"] == {"environment": [0.5, 0.5, 0.5], "default_light": False}, scene["lighting"]
    assert scene["photon_settings"]["global_photons"] == 50_000  # the preview preset's count
    assert any(light["type"] == "environment" for light in scene["lights"]), scene["lights"]
    info = browser.find_element(By.ID, "scene-info").text
    assert "environment 0.5,0.5,0.5" in info and "no default light" in info, info
    assert severe_console_errors(browser) == []
    Select(browser.find_element(By.ID, "quality")).select_by_value("")
    assert browser.find_element(By.ID, "spp").is_enabled()


def _metric(web_server: str, name: str) -> float:
    import urllib.request
    with urllib.request.urlopen(web_server + "/metrics", timeout=30) as r:
        for line in r.read().decode().splitlines():
            if line.startswith(name + " "):
                return float(line.split()[1])
    return 0.0


def test_refine_streams_progressive_passes_until_the_view_changes(browser, web_server):
    img = browser.find_element(By.ID, "frame")
    refine = browser.find_element(By.ID, "refine")
    assert not refine.is_selected()  # off by default: one frame per view
    refine.click()
    # The full frame now comes as the server's progressive stream: pass 1 is
    # that frame, then refinements replace it on screen.
    wait(browser, lambda d: int(img.get_attribute("data-pass") or 0) >= 2, 2 * FRAME_TIMEOUT, "a second refinement")
    assert "progressive=1" in frame_url(browser)
    assert browser.find_element(By.ID, "refinement").text.startswith("pass ")
    assert natural_width(browser) == 64
    streaming = browser.execute_script("return !!window.photonmapViewer.state.stream")
    before = _metric(web_server, "photonmap_progressive_abandoned_total")
    old_url = img.get_attribute("data-url")
    # Orbiting aborts the fetch: the server sees the connection closed and
    # stops the passes; the new view streams its own refinements.
    browser.find_element(By.ID, "viewport").send_keys(Keys.ARROW_LEFT)
    if streaming:
        wait(browser, lambda d: _metric(web_server, "photonmap_progressive_abandoned_total") >= before + 1, 30,
             "the server to see the stream closed")
    wait(browser, lambda d: img.get_attribute("data-url") != old_url and
         "progressive=1" in (img.get_attribute("data-url") or ""), 2 * FRAME_TIMEOUT, "the new view's refinements")
    refine.click()  # off again: a plain full frame
    wait(browser, lambda d: "progressive=1" not in frame_url(d), 2 * FRAME_TIMEOUT, "a plain frame")
    assert browser.execute_script("return window.photonmapViewer.state.stream") is None
    assert browser.find_element(By.ID, "refinement").text == "–"
    assert severe_console_errors(browser) == []


def test_converge_preset_asks_for_a_converged_frame(browser, web_server):
    budget = browser.find_element(By.ID, "time-budget")
    assert not budget.is_enabled()  # only for converge and refine
    Select(browser.find_element(By.ID, "quality")).select_by_value("converge")
    assert budget.is_enabled() and not browser.find_element(By.ID, "spp").is_enabled()
    # An upload cannot converge: its photon counts are those of the default preset, which the passes use.
    assert browser.execute_script("return window.photonmapViewer.uploadParams().get('quality')") == "default"
    before = seq(browser)
    budget.send_keys("2", Keys.TAB)
    wait(browser, lambda d: seq(d) > before and "quality=converge" in frame_url(d) and "time_budget=2" in frame_url(d),
         2 * FRAME_TIMEOUT, "the converged frame")
    url = frame_url(browser)
    assert "spp=" not in url and "progressive=1" not in url, url
    # The last refinement alone, with its pass count and error from the response headers.
    text = browser.find_element(By.ID, "refinement").text
    assert text.startswith("pass ") and "error " in text and "done" in text, text
    assert int(browser.find_element(By.ID, "frame").get_attribute("data-pass")) >= 1
    assert natural_width(browser) == 64
    assert severe_console_errors(browser) == []
    # The download links ask for the same converged frame.
    assert "quality=converge" in browser.find_element(By.ID, "download-png").get_attribute("href")
    budget.clear()
    Select(browser.find_element(By.ID, "quality")).select_by_value("")
    assert not budget.is_enabled()

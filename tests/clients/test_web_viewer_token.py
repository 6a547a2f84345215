"""The web viewer's bearer token, in a real headless Chromium against a real
photonmapd started with --auth-tokens: without the token the API refuses the
page and it says so; with it (typed once, kept in localStorage) every request
carries it, the frame shown and the download links included.

The tests are the steps of one browser session and run in file order.
Skips (with the reason) when selenium, chromium/chromedriver or photonmapd is
missing. Every wait is bounded.
"""

from __future__ import annotations

import pytest

from conftest import REPO, SMALL_PHOTONS, running_photonmapd, start_chromium
from conftest import wait_in_browser as wait

pytest.importorskip("selenium", reason="python3-selenium not installed (apt-get install python3-selenium)")
from selenium.webdriver.common.by import By  # noqa: E402
from selenium.webdriver.common.keys import Keys  # noqa: E402

WEB_DIR = REPO / "clients" / "web"
TOKEN = "viewer-test-token-0123456789abcdef"
BUILD_TIMEOUT = 90
FRAME_TIMEOUT = 45


@pytest.fixture(scope="module")
def auth_server(photonmapd_binary, tmp_path_factory):
    with running_photonmapd(photonmapd_binary, tmp_path_factory.mktemp("viewer-auth"), web_dir=WEB_DIR,
                            tokens={TOKEN: "alpha"}) as srv:
        yield srv


@pytest.fixture(scope="module")
def browser(auth_server):
    d = start_chromium(auth_server.url + "/")
    yield d
    d.quit()


def type_token(driver, token: str) -> None:
    """Replace the field's text as a user would (select all, type), then leave
    it: one "change" event. (WebDriver's clear() would fire one of its own.)"""
    field = driver.find_element(By.ID, "token")
    field.send_keys(Keys.CONTROL, "a")
    field.send_keys(token or Keys.DELETE)
    field.send_keys(Keys.TAB)


def stored_token(driver):
    return driver.execute_script("return localStorage.getItem('photonmap.token')")


def error_code(driver) -> str:
    box = driver.find_element(By.ID, "error")
    return box.get_attribute("data-code") if box.is_displayed() else ""


def test_without_a_token_the_page_says_the_server_needs_one(browser):
    # /healthz stays open; the scene list is refused.
    wait(browser, lambda d: d.find_element(By.ID, "server-health").text == "server ok", 10, "GET /healthz")
    wait(browser, lambda d: error_code(d) == "unauthorized", 10, "the 401 of the scene list")
    assert "needs a token" in browser.find_element(By.ID, "error").text
    assert browser.find_element(By.ID, "token").get_attribute("aria-invalid") == "true"
    assert stored_token(browser) is None


def test_a_wrong_token_is_refused(browser):
    type_token(browser, "wrong-token-wrong-token-wrong")
    wait(browser, lambda d: error_code(d) == "unauthorized" and "not valid" in d.find_element(By.ID, "error").text,
         10, "the wrong token's 401")
    assert browser.find_element(By.ID, "token").get_attribute("aria-invalid") == "true"


def test_a_token_with_a_space_is_refused_before_any_request(browser):
    type_token(browser, "two words")
    wait(browser, lambda d: "visible ASCII" in d.find_element(By.ID, "error").text, 5, "the token format error")
    assert stored_token(browser) == "wrong-token-wrong-token-wrong"  # the last good one is kept


def test_the_right_token_is_kept_and_unlocks_the_api(browser):
    type_token(browser, TOKEN)
    wait(browser, lambda d: not d.find_element(By.ID, "error").is_displayed(), 10, "the error box to clear")
    assert stored_token(browser) == TOKEN
    assert browser.find_element(By.ID, "token").get_attribute("aria-invalid") is None
    wait(browser, lambda d: d.execute_script(
        "return document.querySelector('#scene-select option').textContent") == "(none uploaded)", 10,
         "the (empty) scene list")


def test_upload_build_and_frame_carry_the_token(browser, scene_path):
    for element_id, value in (("global-photons", SMALL_PHOTONS["global_photons"]),
                              ("caustic-photons", SMALL_PHOTONS["caustic_photons"]),
                              ("width", 64), ("height", 64), ("spp", 1)):
        el = browser.find_element(By.ID, element_id)
        el.clear()
        el.send_keys(str(value))
    browser.find_element(By.ID, "scene-file").send_keys(str(scene_path))
    upload = browser.find_element(By.ID, "upload")
    wait(browser, lambda d: upload.is_enabled(), 5, "the upload button to enable")
    upload.click()
    wait(browser, lambda d: d.find_element(By.ID, "build-status").get_attribute("data-status") == "ready",
         BUILD_TIMEOUT, "the build")
    wait(browser, lambda d: int(d.find_element(By.ID, "frame").get_attribute("data-seq") or 0) >= 1
         and d.execute_script("return document.getElementById('frame').naturalWidth") == 64,
         FRAME_TIMEOUT, "the first frame")
    assert browser.find_element(By.ID, "frame").get_attribute("src").startswith("blob:")
    assert not browser.find_element(By.ID, "error").is_displayed()


def test_download_links_fetch_with_the_token(browser):
    png = browser.find_element(By.ID, "download-png")
    wait(browser, lambda d: "disabled" not in png.get_attribute("class"), FRAME_TIMEOUT, "the download links")
    got = browser.execute_async_script("""
        const done = arguments[arguments.length - 1];
        (async () => {
          const out = {};
          for (const id of ['download-png', 'download-exr']) {
            const link = document.getElementById(id);
            const plain = await fetch(link.href);  // what a bare link would send: no token
            const blob = await window.photonmapViewer.downloadBlob(link);
            out[id] = [plain.status, blob.type, Array.from(new Uint8Array(await blob.arrayBuffer()).slice(0, 4))];
          }
          return out;
        })().then(done, (e) => done(String(e)));""")
    assert isinstance(got, dict), got
    assert got["download-png"] == [401, "image/png", [0x89, 0x50, 0x4E, 0x47]], got
    assert got["download-exr"][0] == 401 and got["download-exr"][2] == [0x76, 0x2F, 0x31, 0x01], got


def test_the_token_survives_a_reload(browser, auth_server):
    browser.get(auth_server.url + "/")
    assert browser.find_element(By.ID, "token").get_attribute("value") == TOKEN
    wait(browser, lambda d: any(t.startswith("cornell-glass.gltf") for t in d.execute_script(
        "return Array.from(document.querySelectorAll('#scene-select option'), (o) => o.textContent)")), 10,
         "the tenant's scene in the list")
    assert not browser.find_element(By.ID, "error").is_displayed()


def test_clearing_the_token_forgets_it(browser):
    type_token(browser, "")
    assert stored_token(browser) is None
    browser.find_element(By.ID, "refresh-scenes").click()
    wait(browser, lambda d: error_code(d) == "unauthorized", 10, "the 401 without a token")

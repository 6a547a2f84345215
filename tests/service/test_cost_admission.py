"""The cost model in photonmapd: predictions before work (estimate route,
scene cost, frame headers), admission by predicted cost (413 naming the
flag, the predicted figure and the limit), the per-tenant work quota, the
build guard, stopping rules, and fair queuing between tenants."""

from __future__ import annotations

import threading
import time

import requests

from conftest import SMALL_PHOTONS, assert_error
from photonmapd_process import parse_metrics

TOKEN_A = "token-of-tenant-a-0123456789"
TOKEN_B = "token-of-tenant-b-9876543210"
OPERATOR = "token-of-the-operator-55555555"


def auth(token):
    return {"Authorization": f"Bearer {token}"}


def with_tokens(start_server, tmp_path, *flags):
    f = tmp_path / "tokens.txt"
    f.write_text(f"{TOKEN_A} alpha\n{TOKEN_B} beta\n")
    return start_server("--auth-tokens", str(f), *flags)


def upload(srv, body, params, token=None):
    headers = {"Content-Type": "model/gltf+json", **(auth(token) if token else {})}
    return srv.post("/v1/scenes", data=body, params=params, headers=headers)


def test_a_build_predicted_past_the_budgets_is_refused_naming_the_flag(start_server, cornell_bytes):
    srv = start_server("--max-build-seconds", "20", "--max-build-bytes", "256M")
    big = {"global_photons": 50_000_000, "caustic_photons": 50_000_000}
    err = assert_error(upload(srv, cornell_bytes, big), 413, "too_costly")
    assert err["parameter"] in ("--max-build-bytes", "--max-build-seconds"), err
    assert err["predicted"] > err["limit"], err
    assert err["parameter"] in err["message"], err
    # Seconds alone: a build that fits in memory but not in time.
    srv2 = start_server("--max-build-seconds", "1")
    err = assert_error(upload(srv2, cornell_bytes, {"global_photons": 5_000_000, "caustic_photons": 0}), 413)
    assert err["parameter"] == "--max-build-seconds" and err["predicted"] > 1.0, err
    # Refused before anything was stored or queued.
    assert srv.get("/v1/scenes").json()["scenes"] == []
    assert srv2.get("/v1/scenes").json()["scenes"] == []
    # Within the budgets the same server takes the upload.
    assert upload(srv, cornell_bytes, SMALL_PHOTONS).status_code == 202


def test_predictions_before_and_costs_after(start_server, cornell_bytes):
    srv = start_server()
    r = upload(srv, cornell_bytes, SMALL_PHOTONS)
    assert r.status_code == 202, r.text
    posted = r.json()
    predicted = posted["cost"]["predicted"]
    assert predicted["build_seconds"] > 0 and predicted["build_bytes"] > predicted["map_bytes"] > 0, predicted
    sid = posted["id"]
    scene = srv.wait_ready(sid)
    actual = scene["cost"]["actual"]
    assert actual["map_bytes"] == scene["bytes"]["maps"]
    assert actual["build_seconds"] > 0
    # The pilot's stored fraction predicts the photons stored within 10 %.
    assert abs(predicted["global_stored"] - actual["global_stored"]) <= 0.1 * actual["global_stored"], scene["cost"]

    before = srv.metrics().get("photonmap_frames_rendered_total", 0.0)
    e = srv.get(f"/v1/scenes/{sid}/estimate", params={"width": 96, "height": 64, "quality": "preview"})
    assert e.status_code == 200, e.text
    est = e.json()
    for key in ("build_seconds", "build_bytes", "frame_seconds", "rmse"):
        assert est[key] > 0, est
    assert est["maps_ready"] is True and est["calibrated"] is False
    assert srv.metrics().get("photonmap_frames_rendered_total", 0.0) == before  # nothing rendered

    f = srv.get(f"/v1/scenes/{sid}/frame", params={"width": 96, "height": 64, "quality": "preview"})
    assert f.status_code == 200, f.text
    assert float(f.headers["X-Photonmap-Predicted-Seconds"]) > 0
    error = float(f.headers["X-Photonmap-Error"])
    assert 0 < error < 1, f.headers
    assert f.headers["X-Photonmap-Stopped-By"] == "samples"
    # Once a frame of the scene was measured, its predictions are calibrated by it.
    assert srv.get(f"/v1/scenes/{sid}/estimate", params={"width": 96, "height": 64}).json()["calibrated"] is True
    exr = srv.get(f"/v1/scenes/{sid}/frame", params={"width": 32, "height": 32, "format": "exr"})
    assert exr.status_code == 200 and b"photonmap.error.rmse" in exr.content
    m = srv.metrics()
    assert "photonmap_queued_work_seconds" in m


def test_a_frame_predicted_past_max_frame_seconds_gets_413(start_server, cornell_bytes):
    srv = start_server("--max-frame-seconds", "2")
    sid = upload(srv, cornell_bytes, SMALL_PHOTONS).json()["id"]
    srv.wait_ready(sid)
    err = assert_error(srv.get(f"/v1/scenes/{sid}/frame", params={"width": 2048, "height": 2048, "spp": 64}),
                       413, "too_costly")
    assert err["parameter"] == "--max-frame-seconds" and err["limit"] == 2.0 and err["predicted"] > 2.0, err
    assert err["frame"]["width"] == 2048 and err["frame"]["spp"] == 64, err
    assert srv.get(f"/v1/scenes/{sid}/frame", params={"width": 32, "height": 32}).status_code == 200


def test_the_work_quota_answers_429_with_retry_after(start_server, cornell_bytes):
    srv = start_server("--quota-work-seconds", "3")
    sid = upload(srv, cornell_bytes, SMALL_PHOTONS).json()["id"]
    srv.wait_ready(sid)
    params = {"width": 512, "height": 512, "spp": 4}
    statuses = []
    for _ in range(8):  # bounded: the predicted seconds of 8 such frames pass 3 s a minute
        r = srv.get(f"/v1/scenes/{sid}/frame", params=params)
        statuses.append(r.status_code)
        if r.status_code == 429:
            err = assert_error(r, 429, "quota_exceeded", "--quota-work-seconds")
            assert err["parameter"] == "--quota-work-seconds"
            assert int(r.headers["Retry-After"]) >= 1
            break
    assert statuses[0] == 200 and statuses[-1] == 429, statuses


def test_a_build_that_overruns_its_prediction_is_stopped(start_server, cornell_bytes):
    # A cost scale of 1e-6 makes every prediction tiny: the guard stops the
    # build once it passes the bound's slack (10 s), instead of letting it run.
    srv = start_server("--cost-scale", "0.000001")
    r = upload(srv, cornell_bytes, {"global_photons": 6_000_000, "caustic_photons": 40_000_000})
    assert r.status_code == 202, r.text
    sid = r.json()["id"]
    deadline = time.monotonic() + 90
    while time.monotonic() < deadline:
        s = srv.get(f"/v1/scenes/{sid}").json()
        if s["status"] in ("failed", "ready"):
            break
        time.sleep(0.2)
    assert s["status"] == "failed", s
    assert s["error"]["code"] == "over_budget" and "overran its prediction" in s["error"]["message"], s
    assert_error(srv.get(f"/v1/scenes/{sid}/frame", params={"width": 16, "height": 16, "wait": 0}), 413, "too_costly")


def test_stopping_rules_say_which_one_ended_the_frame(start_server, cornell_bytes):
    srv = start_server()
    sid = upload(srv, cornell_bytes, SMALL_PHOTONS).json()["id"]
    srv.wait_ready(sid)
    base = {"width": 48, "height": 48, "quality": "preview"}
    plain = srv.get(f"/v1/scenes/{sid}/frame", params=base)
    e0 = float(plain.headers["X-Photonmap-Error"])
    target = 0.7 * e0
    r = srv.get(f"/v1/scenes/{sid}/frame", params={**base, "target_error": target})
    assert r.status_code == 200, r.text
    rule = r.headers["X-Photonmap-Stopped-By"]
    assert rule in ("target_error", "error_floor"), r.headers
    if rule == "target_error":
        assert float(r.headers["X-Photonmap-Error"]) <= target
        assert int(r.headers["X-Photonmap-Rounds"]) > 1
    budget = srv.get(f"/v1/scenes/{sid}/frame", params={**base, "time_budget": 0.001, "target_error": 1e-6})
    assert budget.headers["X-Photonmap-Stopped-By"] in ("time_budget", "error_floor"), budget.headers
    assert_error(srv.get(f"/v1/scenes/{sid}/frame", params={**base, "target_error": -1}), 400, mentions="target_error")


def test_one_tenants_backlog_delays_anothers_frame_by_about_one_slice(start_server, tmp_path, cornell_bytes):
    """Ordering, not timing: with one render worker, tenant A queues six
    costly frames; tenant B's small frame, asked after them, comes back
    before A's third (first come, first served would put it after all six)."""
    srv = with_tokens(start_server, tmp_path, "--render-threads", "1", "--metrics-token", OPERATOR)
    a = upload(srv, cornell_bytes, SMALL_PHOTONS, TOKEN_A).json()["id"]
    b = upload(srv, cornell_bytes, {**SMALL_PHOTONS, "seed": 7}, TOKEN_B).json()["id"]
    for sid, token in ((a, TOKEN_A), (b, TOKEN_B)):
        deadline = time.monotonic() + 60
        while srv.get(f"/v1/scenes/{sid}", headers=auth(token)).json()["status"] != "ready":
            assert time.monotonic() < deadline
            time.sleep(0.1)
    done: list[str] = []
    lock = threading.Lock()

    def frame(sid, token, params, tag):
        # Own connections: a requests.Session is not for many threads at once.
        r = requests.get(f"{srv.url}/v1/scenes/{sid}/frame", params=params, headers=auth(token), timeout=120)
        with lock:
            done.append(f"{tag}:{r.status_code}")

    heavy = {"width": 320, "height": 320, "spp": 4, "max_spp": 4}
    threads = [threading.Thread(target=frame, args=(a, TOKEN_A, {**heavy, "seed": i}, "A")) for i in range(6)]
    for t in threads:
        t.start()
    deadline = time.monotonic() + 30
    def waiting():
        r = requests.get(f"{srv.url}/metrics", headers=auth(OPERATOR), timeout=10)
        return parse_metrics(r.text).get("photonmap_render_queue_waiting", 0) if r.ok else 0

    while waiting() < 4:
        assert time.monotonic() < deadline, "A's frames never queued"
        time.sleep(0.02)
    tb = threading.Thread(target=frame, args=(b, TOKEN_B, {"width": 32, "height": 32}, "B"))
    tb.start()
    for t in [*threads, tb]:
        t.join(timeout=150)
    assert len(done) == 7 and all(d.endswith(":200") for d in done), done
    assert done.index("B:200") <= 2, done

"""Bearer tokens and tenants (--auth-tokens), per-tenant quotas answered 429 +
Retry-After, and CORS origins."""

from __future__ import annotations

import time

import requests

from conftest import SMALL_FRAME, SMALL_PHOTONS, assert_error

TOKEN_A = "token-of-tenant-a-0123456789"
TOKEN_B = "token-of-tenant-b-9876543210"


def with_tokens(start_server, tmp_path, *flags):
    f = tmp_path / "tokens.txt"
    f.write_text(f"# token tenant\n{TOKEN_A} alpha\n\n{TOKEN_B} beta\n")
    return start_server("--auth-tokens", str(f), *flags)


def auth(token):
    return {"Authorization": f"Bearer {token}"}


def upload(srv, body, token=None, params=None):
    headers = {"Content-Type": "model/gltf+json", **(auth(token) if token else {})}
    return srv.post("/v1/scenes", data=body, params=params or SMALL_PHOTONS, headers=headers)


def test_requests_need_a_valid_token_except_healthz(start_server, tmp_path, cornell_bytes):
    srv = with_tokens(start_server, tmp_path)
    r = srv.get("/v1/scenes")
    assert_error(r, 401, "unauthorized", "Bearer")
    assert r.headers["WWW-Authenticate"].startswith("Bearer")
    assert_error(srv.get("/v1/scenes", headers=auth("not-a-token-at-all-xxxx")), 401, "unauthorized")
    assert_error(srv.get("/metrics"), 401, "unauthorized")
    # Refused before the body is read: a 60 MB upload without a token costs nothing.
    assert_error(upload(srv, b" " * (60 << 20)), 401, "unauthorized")
    assert srv.get("/healthz").status_code == 200
    assert srv.get("/v1/scenes", headers=auth(TOKEN_A)).json() == {"scenes": []}


def test_tenants_see_only_their_scenes_and_share_identical_bytes(start_server, tmp_path, cornell_bytes):
    srv = with_tokens(start_server, tmp_path)
    a = upload(srv, cornell_bytes, TOKEN_A)
    assert a.status_code == 202, a.text
    sid = a.json()["id"]
    assert_error(srv.get(f"/v1/scenes/{sid}", headers=auth(TOKEN_B)), 404, "not_found")
    assert_error(srv.get(f"/v1/scenes/{sid}/frame", params=SMALL_FRAME, headers=auth(TOKEN_B)), 404)
    assert srv.get("/v1/scenes", headers=auth(TOKEN_B)).json() == {"scenes": []}
    assert_error(srv.request("DELETE", f"/v1/scenes/{sid}", headers=auth(TOKEN_B)), 404)

    b = upload(srv, cornell_bytes, TOKEN_B)  # the same bytes: stored once, now visible to both
    # Answered as a fresh upload (202): nothing tells B that A holds the scene.
    assert b.status_code == 202 and b.json()["id"] == sid, b.text
    stored = [p for p in (srv.data_dir / "scenes").iterdir() if p.is_dir() and not p.name.startswith(".")]
    assert [p.name for p in stored] == [sid]
    assert [s["id"] for s in srv.get("/v1/scenes", headers=auth(TOKEN_B)).json()["scenes"]] == [sid]

    assert srv.request("DELETE", f"/v1/scenes/{sid}", headers=auth(TOKEN_A)).status_code == 204
    assert_error(srv.get(f"/v1/scenes/{sid}", headers=auth(TOKEN_A)), 404)
    assert srv.get(f"/v1/scenes/{sid}", headers=auth(TOKEN_B)).status_code == 200
    assert srv.request("DELETE", f"/v1/scenes/{sid}", headers=auth(TOKEN_B)).status_code == 204
    assert not (srv.data_dir / "scenes" / sid).exists()


def test_thirty_seeds_hit_the_build_quota(start_server, cornell_bytes):
    """30 POSTs with 30 seeds (30 distinct scenes) meet the build quota: 429 with
    Retry-After instead of 30 queued builds."""
    srv = start_server()
    codes, retry = [], []
    for seed in range(30):
        r = upload(srv, cornell_bytes, params={"global_photons": 400_000, "caustic_photons": 0, "seed": seed})
        codes.append(r.status_code)
        if r.status_code == 429:
            assert_error(r, 429, "quota_exceeded", "--quota-builds")
            retry.append(int(r.headers["Retry-After"]))
    assert set(codes) <= {202, 429}, codes
    assert codes.count(202) <= 8 + 2, codes  # the default quota of 8, plus builds finished meanwhile
    assert codes.count(429) >= 10 and min(retry) >= 1, codes


def test_scene_and_byte_quotas_per_tenant(start_server, tmp_path, cornell_bytes):
    srv = with_tokens(start_server, tmp_path, "--quota-scenes", "2", "--quota-bytes", str(3 * len(cornell_bytes)))
    for seed in (1, 2):
        assert upload(srv, cornell_bytes, TOKEN_A, {**SMALL_PHOTONS, "seed": seed}).status_code == 202
    r = upload(srv, cornell_bytes, TOKEN_A, {**SMALL_PHOTONS, "seed": 3})
    assert_error(r, 429, "quota_exceeded", "--quota-scenes")
    assert int(r.headers["Retry-After"]) >= 1
    # Another tenant has its own quota.
    assert upload(srv, cornell_bytes, TOKEN_B, {**SMALL_PHOTONS, "seed": 3}).status_code == 202
    srv2 = with_tokens(start_server, tmp_path, "--quota-bytes", str(len(cornell_bytes) + 10))
    assert upload(srv2, cornell_bytes, TOKEN_A, {**SMALL_PHOTONS, "seed": 1}).status_code == 202
    assert_error(upload(srv2, cornell_bytes, TOKEN_A, {**SMALL_PHOTONS, "seed": 2}), 429, "quota_exceeded",
                 "--quota-bytes")


def test_frames_per_second_quota(start_server, cornell_bytes):
    srv = start_server("--quota-frames-per-second", "1")
    sid = upload(srv, cornell_bytes).json()["id"]
    srv.wait_ready(sid)
    codes = []
    t0 = time.monotonic()
    for _ in range(6):
        r = srv.get(f"/v1/scenes/{sid}/frame", params={"width": 8, "height": 8, "spp": 1})
        codes.append(r.status_code)
        if r.status_code == 429:
            assert_error(r, 429, "quota_exceeded", "frames per second")
            assert int(r.headers["Retry-After"]) >= 1
    if time.monotonic() - t0 < 2.0:  # six frames within the burst window: some were over the rate
        assert 429 in codes and 200 in codes, codes


def test_cors_origins(start_server):
    srv = start_server("--cors-origin", "http://viewer.example")
    pre = srv.request("OPTIONS", "/v1/scenes", headers={"Origin": "http://viewer.example",
                                                          "Access-Control-Request-Method": "POST",
                                                          "Access-Control-Request-Headers": "authorization"})
    assert pre.status_code == 204, pre.text
    assert pre.headers["Access-Control-Allow-Origin"] == "http://viewer.example"
    assert "POST" in pre.headers["Access-Control-Allow-Methods"]
    assert "Authorization" in pre.headers["Access-Control-Allow-Headers"]
    r = srv.get("/v1/scenes", headers={"Origin": "http://viewer.example"})
    assert r.headers["Access-Control-Allow-Origin"] == "http://viewer.example"
    other = srv.get("/v1/scenes", headers={"Origin": "http://evil.example"})
    assert other.status_code == 200 and "Access-Control-Allow-Origin" not in other.headers
    bad = srv.request("OPTIONS", "/v1/scenes", headers={"Origin": "http://evil.example",
                                                          "Access-Control-Request-Method": "POST"})
    assert_error(bad, 403, "forbidden")

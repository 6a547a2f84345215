"""Tenants against each other and against their quotas: simultaneous uploads
racing the quota check, a duplicate upload that showed another tenant's
metadata, camera paths outside every quota, a full disk at the owners file,
and operational data (/healthz, /metrics, the timing of a 404) open to any
tenant. Every test runs against a real photonmapd on 127.0.0.1."""

from __future__ import annotations

import concurrent.futures
import os
import socket
import statistics
import subprocess
import time

import pytest
import requests

from conftest import SMALL_PHOTONS, assert_error
from hostile import MiB, connect, current_rss, read_response

TOKEN_A = "token-of-tenant-a-0123456789"
TOKEN_B = "token-of-tenant-b-9876543210"
OPERATOR = "operator-token-5555555555555"


def with_tokens(start_server, tmp_path, *flags, data_dir=None):
    f = tmp_path / "tokens.txt"
    f.write_text(f"{TOKEN_A} alpha\n{TOKEN_B} beta\n")
    return start_server("--auth-tokens", str(f), *flags, data_dir=data_dir)


def auth(token):
    return {"Authorization": f"Bearer {token}"}


def upload(srv, body, token, params=None, timeout=120):
    return requests.post(srv.url + "/v1/scenes", data=body, params=params or SMALL_PHOTONS, timeout=timeout,
                         headers={"Content-Type": "model/gltf+json", **auth(token)})


def stored_ids(srv) -> list[str]:
    return sorted(p.name for p in (srv.data_dir / "scenes").iterdir() if p.is_dir() and not p.name.startswith("."))


# -- quota race ----------------------------------------------------------------------
@pytest.mark.time_limit(180)
def test_simultaneous_uploads_cannot_pass_the_quotas(start_server, tmp_path, cornell_bytes):
    """12 simultaneous uploads with --quota-scenes 3 --quota-builds 2: quotas are checked
    and reserved in one step, so no more pass than the quotas allow."""
    srv = with_tokens(start_server, tmp_path, "--quota-scenes", "3", "--quota-builds", "2")
    params = [{"global_photons": 3_000_000, "caustic_photons": 0, "seed": s} for s in range(12)]
    with concurrent.futures.ThreadPoolExecutor(12) as pool:
        answers = list(pool.map(lambda p: upload(srv, cornell_bytes, TOKEN_A, p), params))
    codes = sorted(a.status_code for a in answers)
    print(f"12 simultaneous uploads: {codes}, {len(stored_ids(srv))} stored")
    assert set(codes) <= {202, 429}, [a.text[:200] for a in answers]
    assert codes.count(202) <= 2, codes
    for a in answers:
        if a.status_code == 429:
            assert_error(a, 429, "quota_exceeded")
    assert len(stored_ids(srv)) <= 3
    for sid in stored_ids(srv):
        srv.request("DELETE", f"/v1/scenes/{sid}", headers=auth(TOKEN_A))


# -- cross-tenant metadata -----------------------------------------------------------
def comparable(resource: dict) -> dict:
    """The resource less what differs between any two uploads in time."""
    r = dict(resource)
    for k in ("created", "progress", "phase", "status"):
        r.pop(k, None)
    return r


@pytest.mark.time_limit(400)
def test_a_duplicate_upload_shows_nothing_of_the_other_tenant(start_server, tmp_path, cornell_bytes):
    """B's upload of A's bytes is answered as a fresh upload: B's own name, created time
    and build, and A's camera path stays A's."""
    srv = with_tokens(start_server, tmp_path)
    a = upload(srv, cornell_bytes, TOKEN_A, {**SMALL_PHOTONS, "name": "alpha-secret"})
    assert a.status_code == 202, a.text
    sid = a.json()["id"]
    deadline = time.monotonic() + 150
    while srv.get(f"/v1/scenes/{sid}", headers=auth(TOKEN_A)).json()["status"] != "ready":
        assert time.monotonic() < deadline
        time.sleep(0.05)
    pose = {"eye": [0.0, 1.0, 3.4], "target": [0.0, 1.0, 0.0]}
    path = srv.post(f"/v1/scenes/{sid}/paths", json={"poses": [pose]}, headers=auth(TOKEN_A))
    assert path.status_code == 201, path.text
    pid = path.json()["id"]

    # What a fresh upload of these bytes answers: the same bytes on a server of its own.
    fresh_srv = with_tokens(start_server, tmp_path)
    fresh = upload(fresh_srv, cornell_bytes, TOKEN_B, {**SMALL_PHOTONS, "name": "beta"})

    time.sleep(0.01)
    b = upload(srv, cornell_bytes, TOKEN_B, {**SMALL_PHOTONS, "name": "beta"})
    assert b.status_code == fresh.status_code == 202, (b.status_code, b.text[:300])
    body = b.json()
    assert body["id"] == sid
    assert body["name"] == "beta"
    assert body["created"] > a.json()["created"]
    assert body["status"] in ("queued", "building") and fresh.json()["status"] in ("queued", "building")
    assert body["progress"] == fresh.json()["progress"] == 0.0
    assert "timings" not in body and "photons" not in body
    assert comparable(body) == comparable(fresh.json())
    varying = {"Date", "Server-Timing", "Content-Length", "Keep-Alive", "Connection"}
    assert set(b.headers) - varying == set(fresh.headers) - varying
    # A still sees its own name; B cannot read A's path.
    assert srv.get(f"/v1/scenes/{sid}", headers=auth(TOKEN_A)).json()["name"] == "alpha-secret"
    assert srv.get(f"/v1/scenes/{sid}", headers=auth(TOKEN_B)).json()["name"] == "beta"
    assert_error(srv.get(f"/v1/scenes/{sid}/paths/{pid}", headers=auth(TOKEN_B)), 404, "not_found")
    assert srv.get(f"/v1/scenes/{sid}/paths/{pid}", headers=auth(TOKEN_A)).status_code == 200
    # B is shown a build of its own; then the shared maps are ready for it too.
    shown = srv.get(f"/v1/scenes/{sid}", headers=auth(TOKEN_B)).json()
    assert shown["status"] in ("queued", "building") and "timings" not in shown, shown["status"]
    deadline = time.monotonic() + 150
    while srv.get(f"/v1/scenes/{sid}", headers=auth(TOKEN_B)).json()["status"] != "ready":
        assert time.monotonic() < deadline
        time.sleep(0.05)
    # Stored once all the same.
    assert stored_ids(srv) == [sid]


def test_the_first_uploader_does_not_name_the_scene_for_the_next(start_server, tmp_path, cornell_bytes):
    """Each tenant sees the name it gave; the first uploader does not name the scene for the next."""
    srv = with_tokens(start_server, tmp_path)
    b = upload(srv, cornell_bytes, TOKEN_B, {**SMALL_PHOTONS, "name": "chosen-by-beta"})
    a = upload(srv, cornell_bytes, TOKEN_A, {**SMALL_PHOTONS, "name": "alpha"})
    assert a.json()["id"] == b.json()["id"]
    assert a.json()["name"] == "alpha"
    listed = srv.get("/v1/scenes", headers=auth(TOKEN_A)).json()["scenes"]
    assert [s["name"] for s in listed] == ["alpha"]


# -- camera path quotas --------------------------------------------------------------
@pytest.mark.time_limit(180)
def test_camera_paths_count_in_the_tenant_quota(start_server, tmp_path, cornell_bytes):
    """Large camera paths count in the tenant's path quota (--quota-paths, --quota-path-bytes): 429 past it."""
    srv = with_tokens(start_server, tmp_path, "--quota-paths", "20", "--quota-path-bytes", "4M")
    sid = upload(srv, cornell_bytes, TOKEN_A).json()["id"]
    rss0 = current_rss(srv)
    codes = []
    t0 = time.monotonic()
    for i in range(200):
        poses = [{"eye": [0.001 * k, 1.0, 3.4 + i], "target": [0.0, 1.0, 0.0]} for k in range(2_000)]
        r = srv.post(f"/v1/scenes/{sid}/paths", json={"poses": poses}, headers=auth(TOKEN_A))
        codes.append(r.status_code)
        if r.status_code == 429:
            assert_error(r, 429, "quota_exceeded")
            assert "--quota-path" in r.json()["error"]["message"]
        if codes.count(429) >= 5 or time.monotonic() - t0 > 150:
            break
    stored = sum(f.stat().st_size for f in (srv.data_dir / "scenes" / sid / "paths").iterdir())
    grew = current_rss(srv) - rss0
    print(f"paths: {codes.count(201)} stored ({stored / MiB:.1f} MiB), then {codes.count(429)} x 429; "
          f"RSS +{grew / MiB:.1f} MiB")
    assert 429 in codes
    assert codes.count(201) <= 20
    assert stored <= 4 * MiB + 64 * 1024
    assert grew < 48 * MiB
    # Another tenant's quota is its own.
    sid_b = upload(srv, cornell_bytes, TOKEN_B).json()["id"]
    assert srv.post(f"/v1/scenes/{sid_b}/paths", json={"poses": [poses[0]]}, headers=auth(TOKEN_B)).status_code == 201


# -- disk full at the owners file ------------------------------------------------------
def test_full_disk_at_the_owners_file_leaves_no_orphan(start_server, tmp_path, cornell_bytes):
    """A disk that fills exactly at the owners file: 507, and no scene directory is left
    behind without owners."""
    data = tmp_path / "ownersfull"
    data.mkdir()
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=4m", "tmpfs", str(data)], capture_output=True)
    if r.returncode != 0:
        pytest.skip(f"cannot mount a small tmpfs here: {r.stderr.decode(errors='replace').strip()}")
    try:
        srv = with_tokens(start_server, tmp_path, data_dir=data)
        first = upload(srv, cornell_bytes, TOKEN_A)
        assert first.status_code == 202, first.text
        sid = first.json()["id"]
        sizes = [(data / "scenes" / sid / f).stat().st_size for f in ("scene.bin", "scene.json")]
        assert srv.request("DELETE", f"/v1/scenes/{sid}", headers=auth(TOKEN_A)).status_code == 204
        assert stored_ids(srv) == []
        # Fill the file system, then free exactly the pages scene.bin and scene.json need.
        filler = data / "filler"
        fd = os.open(filler, os.O_WRONLY | os.O_CREAT, 0o644)
        try:
            for _ in range(10_000):  # bounded: 4 MiB is 1024 pages
                os.write(fd, b"\0" * 4096)
        except OSError:
            pass
        finally:
            os.close(fd)
        page = 4096
        need = sum((s + page - 1) // page * page for s in sizes)
        os.truncate(filler, max(0, filler.stat().st_size - need))
        again = upload(srv, cornell_bytes, TOKEN_A)
        filler.unlink()
        if again.status_code == 202:
            pytest.skip("the owners file fitted: the tmpfs accounting differs here")
        assert_error(again, 507, "insufficient_storage")
        # No directory without owners is left: every stored scene is somebody's.
        for s in stored_ids(srv):
            assert (data / "scenes" / s / "owners").is_file(), f"scene {s} was left with no owners"
        assert upload(srv, cornell_bytes, TOKEN_A).status_code == 202
        assert srv.stop() == 0
    finally:
        subprocess.run(["umount", "-l", str(data)], capture_output=True)


# -- operational data ----------------------------------------------------------------
def test_healthz_is_status_only_and_metrics_need_the_operator_token(start_server, tmp_path, cornell_bytes):
    """/healthz answers only its status to anyone but the operator, and /metrics needs
    the operator's token."""
    srv = with_tokens(start_server, tmp_path, "--metrics-token", OPERATOR)
    assert upload(srv, cornell_bytes, TOKEN_A).status_code == 202
    h = srv.get("/healthz")
    assert h.status_code == 200
    assert h.json() == {"status": "ok"}, h.json()
    assert_error(srv.get("/metrics", headers=auth(TOKEN_A)), 403, "forbidden")
    assert_error(srv.get("/metrics"), 401, "unauthorized")
    m = srv.get("/metrics", headers=auth(OPERATOR))
    assert m.status_code == 200 and "photonmap_scenes_stored" in m.text
    # The operator token is no tenant's: it cannot upload or list.
    assert_error(srv.get("/v1/scenes", headers=auth(OPERATOR)), 401, "unauthorized")
    detailed = srv.get("/healthz", headers=auth(OPERATOR)).json()
    assert detailed["status"] == "ok" and "cache_bytes" in detailed


def test_metrics_refused_to_tenants_without_an_operator_token(start_server, tmp_path):
    srv = with_tokens(start_server, tmp_path)
    assert_error(srv.get("/metrics", headers=auth(TOKEN_A)), 403, "forbidden")


def _median_404(s: socket.socket, path: str, n: int) -> list[float]:
    out = []
    for _ in range(n):
        t0 = time.perf_counter()
        s.sendall(f"GET {path} HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer {TOKEN_B}\r\n\r\n".encode())
        status, _, _ = read_response(s, timeout=10)
        out.append(time.perf_counter() - t0)
        assert status == 404
    return out


@pytest.mark.time_limit(120)
def test_a_404_for_another_tenants_id_takes_as_long_as_for_an_unknown_id(start_server, tmp_path, cornell_bytes):
    """A 404 for an id another tenant holds takes as long as for an unknown id."""
    srv = with_tokens(start_server, tmp_path)
    sid = upload(srv, cornell_bytes, TOKEN_A).json()["id"]
    unknown = "0123456789abcdef" if sid != "0123456789abcdef" else "fedcba9876543210"
    theirs, nobodys = [], []
    with connect(srv) as s:
        _median_404(s, f"/v1/scenes/{sid}", 50)  # warm up
        for _ in range(10):  # interleaved rounds: drift on a busy machine hits both alike
            theirs += _median_404(s, f"/v1/scenes/{sid}", 40)
            nobodys += _median_404(s, f"/v1/scenes/{unknown}", 40)
    d = (statistics.median(theirs) - statistics.median(nobodys)) * 1e6
    print(f"404 median: another tenant's id {statistics.median(theirs) * 1e6:.0f} us, "
          f"unknown id {statistics.median(nobodys) * 1e6:.0f} us, difference {d:.1f} us")
    assert abs(d) < 25, f"difference {d:.1f} us"

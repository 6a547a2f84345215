"""Stored scenes verify themselves, a corrupt scene.json is
handled, a read-only or full data directory answers 507 without naming server
paths and /healthz says degraded, and no temporary file is left behind. Each
test repeats the attack against a real photonmapd."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import pytest

from conftest import SMALL_FRAME, SMALL_PHOTONS, assert_error

PATH_BODY = {"poses": [{"eye": [0.0, 1.0, 3.4], "target": [0.0, 1.0, 0.0]},
                        {"eye": [0.3, 1.0, 3.4], "target": [0.0, 1.0, 0.0]}]}


def stored_dir(data: Path, sid: str) -> Path:
    return data / "scenes" / sid


def temporaries(data: Path) -> list[Path]:
    return [p for p in data.rglob("*") if ".tmp-" in p.name or ".trash-" in p.name]


def upload_ready(srv, body: bytes) -> str:
    r = srv.upload(body, SMALL_PHOTONS)
    assert r.status_code in (200, 202), r.text
    sid = r.json()["id"]
    srv.wait_ready(sid)
    return sid


def test_corrupt_scene_bin_is_quarantined_and_a_reupload_repairs_it(start_server, cornell_bytes, tmp_path):
    data = tmp_path / "m1"
    srv = start_server(data_dir=data)
    sid = upload_ready(srv, cornell_bytes)
    good = srv.get(f"/v1/scenes/{sid}/frame", params=SMALL_FRAME)
    assert good.status_code == 200
    assert srv.stop() == 0

    # The attack: one byte of the stored upload flipped while the server is down.
    blob = stored_dir(data, sid) / "scene.bin"
    raw = bytearray(blob.read_bytes())
    raw[len(raw) // 2] ^= 0x20
    blob.write_bytes(bytes(raw))

    srv = start_server(data_dir=data)
    scene = srv.scene(sid)
    assert scene["status"] == "corrupt", scene
    assert scene["error"]["code"] == "corrupt"
    # Frames do not blame the client (422) and start no build.
    err = assert_error(srv.get(f"/v1/scenes/{sid}/frame", params=SMALL_FRAME), 409, "corrupt")
    assert "upload" in err["message"] and str(data) not in err["message"]
    assert srv.metric("photonmap_builds_started_total") == 0

    # Re-uploading the original bytes repairs the stored copy.
    r = srv.upload(cornell_bytes, SMALL_PHOTONS)
    assert r.status_code == 202, r.text
    assert r.json()["id"] == sid
    srv.wait_ready(sid)
    again = srv.get(f"/v1/scenes/{sid}/frame", params=SMALL_FRAME)
    assert again.status_code == 200 and again.content == good.content
    assert blob.read_bytes() == cornell_bytes
    assert srv.stop() == 0
    # ...and stays repaired across a restart.
    srv = start_server(data_dir=data)
    assert srv.scene(sid)["status"] != "corrupt"


def test_scene_bin_corrupted_while_running_is_caught_when_it_is_read(start_server, cornell_bytes, tmp_path):
    data = tmp_path / "m1b"
    # A cache budget of 1 byte: the maps are dropped once the next scene is
    # built, so the next frame reloads scene.bin from the store.
    srv = start_server("--cache-bytes", "1", data_dir=data)
    sid = upload_ready(srv, cornell_bytes)
    blob = stored_dir(data, sid) / "scene.bin"
    blob.write_bytes(blob.read_bytes()[:-10])
    other = srv.upload(cornell_bytes, {**SMALL_PHOTONS, "seed": 9}).json()["id"]
    srv.wait_ready(other)
    r = srv.get(f"/v1/scenes/{sid}/frame", params={**SMALL_FRAME, "wait": 30})
    assert_error(r, 409, "corrupt")
    assert srv.scene(sid)["status"] == "corrupt"


def test_corrupt_scene_json_is_removed_and_reuploads_succeed(start_server, cornell_bytes, tmp_path):
    data = tmp_path / "m2"
    srv = start_server(data_dir=data)
    sid = upload_ready(srv, cornell_bytes)
    assert srv.stop() == 0
    (stored_dir(data, sid) / "scene.json").write_text('{"id": "' + sid + '", "photon_settings": ')

    srv = start_server(data_dir=data)
    assert "removed stored scene " + sid in srv.log_path.read_text(errors="replace")
    assert not stored_dir(data, sid).exists(), "the unreadable scene's directory was left"
    assert_error(srv.get(f"/v1/scenes/{sid}"), 404)
    for _ in range(2):  # the first stores it afresh, the second finds it stored
        r = srv.upload(cornell_bytes, SMALL_PHOTONS)
        assert r.status_code in (200, 202), r.text
    srv.wait_ready(sid)
    assert srv.get(f"/v1/scenes/{sid}/frame", params=SMALL_FRAME).status_code == 200


def test_scene_json_corrupted_while_running_does_not_make_uploads_fail(start_server, cornell_bytes, tmp_path):
    data = tmp_path / "m2b"
    srv = start_server(data_dir=data)
    sid = upload_ready(srv, cornell_bytes)
    assert srv.stop() == 0
    # Another replica's view: the directory is there but its scene.json broken
    # and this server has never indexed it.
    os.rename(stored_dir(data, sid), tmp_path / "held")
    srv = start_server(data_dir=data)
    os.rename(tmp_path / "held", stored_dir(data, sid))
    (stored_dir(data, sid) / "scene.json").write_text("not json")
    r = srv.upload(cornell_bytes, SMALL_PHOTONS)
    assert r.status_code == 202, r.text
    json.loads((stored_dir(data, sid) / "scene.json").read_text())  # repaired in place
    srv.wait_ready(sid)


def _as_unprivileged() -> list[str] | None:
    """Root ignores directory permissions: run photonmapd as nobody then."""
    if os.geteuid() != 0:
        return []
    setpriv = shutil.which("setpriv")
    if not setpriv:
        return None
    return [setpriv, "--reuid=nobody", "--regid=nogroup", "--clear-groups"]


def _assert_storage_error(r, data: Path) -> None:
    err = assert_error(r, 507, "insufficient_storage")
    assert "/" not in err["message"], f"the message names a server path: {err['message']}"
    assert str(data) not in r.text


def test_read_only_data_dir_answers_507_and_health_degraded(start_server, cornell_bytes, tmp_path):
    wrapper = _as_unprivileged()
    if wrapper is None:
        pytest.skip("running as root without setpriv: cannot make a directory read-only to photonmapd")
    # Outside pytest's private (0700) temporary tree, so that nobody can reach it.
    base = Path(tempfile.mkdtemp(prefix="pm-readonly-"))
    os.chmod(base, 0o755)
    data = base / "data"
    srv = start_server(data_dir=data)  # a scene stored while still writable
    sid = upload_ready(srv, cornell_bytes)
    assert srv.stop() == 0
    for p in [data, *data.rglob("*")]:
        os.chmod(p, 0o555 if p.is_dir() else 0o444)
    try:
        srv = start_server(data_dir=data, wrapper=wrapper)
        health = srv.get("/healthz")
        assert health.status_code == 200
        assert health.json()["status"] == "degraded", health.json()
        assert "cannot be written" in health.json()["problems"][0]
        assert str(data) not in health.text

        _assert_storage_error(srv.upload(cornell_bytes, {**SMALL_PHOTONS, "seed": 5}), data)
        _assert_storage_error(srv.post(f"/v1/scenes/{sid}/paths", json=PATH_BODY), data)
        _assert_storage_error(srv.request("DELETE", f"/v1/scenes/{sid}"), data)
        # Frames of stored scenes still work.
        srv.wait_ready(sid)
        assert srv.get(f"/v1/scenes/{sid}/frame", params=SMALL_FRAME).status_code == 200
        assert temporaries(data) == []

        # Writable again: health recovers without a restart.
        for p in [data, *data.rglob("*")]:
            if p.is_dir():
                os.chmod(p, 0o777)  # writable for nobody too
        assert srv.get("/healthz").json()["status"] == "ok"
        assert srv.post(f"/v1/scenes/{sid}/paths", json=PATH_BODY).status_code in (200, 201)
    finally:
        for p in [data, *data.rglob("*")]:
            if p.is_dir():
                os.chmod(p, 0o755)
        shutil.rmtree(base, ignore_errors=True)


def test_full_data_dir_answers_507_and_leaves_no_temporary(start_server, cornell_bytes, tmp_path):
    data = tmp_path / "m3full"
    data.mkdir()
    # A 1 MiB tmpfs: the Cornell upload (640 KB) fits, a 1 MB padded one does not.
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=1m", "tmpfs", str(data)], capture_output=True)
    if r.returncode != 0:
        pytest.skip(f"cannot mount a small tmpfs here: {r.stderr.decode(errors='replace').strip()}")
    try:
        srv = start_server(data_dir=data)
        sid = upload_ready(srv, cornell_bytes)
        big = json.loads(cornell_bytes)
        big.setdefault("extras", {})["padding"] = "x" * 1_000_000
        _assert_storage_error(srv.upload(json.dumps(big).encode()), data)
        assert srv.get("/healthz").json()["status"] == "degraded"
        assert temporaries(data) == []
        # Fill the rest so that even a camera path cannot be written.
        filler = data / "filler"
        fd = os.open(filler, os.O_WRONLY | os.O_CREAT, 0o644)
        try:
            for _ in range(100_000):  # bounded: 1 MiB is 256 blocks
                os.write(fd, b"\0" * 4096)
        except OSError:
            pass
        finally:
            os.close(fd)
        _assert_storage_error(srv.post(f"/v1/scenes/{sid}/paths", json=PATH_BODY), data)
        assert temporaries(data) == []
        filler.unlink()
        assert srv.get("/healthz").json()["status"] == "ok"
        assert srv.stop() == 0
    finally:
        subprocess.run(["umount", "-l", str(data)], capture_output=True)


def test_startup_removes_stale_temporaries(start_server, cornell_bytes, tmp_path):
    data = tmp_path / "tmpclean"
    srv = start_server(data_dir=data)
    sid = upload_ready(srv, cornell_bytes)
    assert srv.stop() == 0
    # What a crash leaves: an upload directory, a path file, a repair file.
    old = time.time() - 3600
    leftovers = [data / "scenes" / ".tmp-123", stored_dir(data, sid) / "paths" / ".tmp-456",
                 stored_dir(data, sid) / "scene.bin.tmp-789"]
    leftovers[0].mkdir()
    (leftovers[0] / "scene.bin").write_bytes(b"x")
    leftovers[1].write_text("{}")
    leftovers[2].write_bytes(b"x")
    fresh = data / "scenes" / ".tmp-999"  # another replica's write in progress
    fresh.mkdir()
    for p in leftovers:
        os.utime(p, (old, old))
    srv = start_server(data_dir=data)
    assert [p for p in leftovers if p.exists()] == []
    assert fresh.exists(), "a young temporary (another replica's write in progress) was removed"
    assert srv.scene(sid)["status"] in ("stored", "queued", "building", "ready")

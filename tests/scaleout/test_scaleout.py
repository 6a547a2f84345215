"""photonmapd replicas behind HAProxy (deploy/haproxy/haproxy.cfg),
sharing one data directory, on loopback."""

from __future__ import annotations

import hashlib
import io
import signal
import threading
import time

from photonmap_client import Client, png_codec, render_tiled

from conftest import SMALL_FRAME, upload


def test_uploads_through_the_proxy_are_built_exactly_once(cluster, cornell_bytes):
    p = cluster.proxy
    ids = [upload(p, cornell_bytes, seed=s) for s in range(1, 7)]
    assert len(set(ids)) == 6
    owners = {}
    for sid in ids:
        for _ in range(2):
            r = p.get(f"/v1/scenes/{sid}/frame", params=SMALL_FRAME)
            assert r.status_code == 200, r.text
            owners.setdefault(sid, set()).add(r.headers["X-Photonmap-Replica"])
    # Each scene has one owner, and every scene's maps were built once in all.
    assert all(len(o) == 1 for o in owners.values()), owners
    assert len({next(iter(o)) for o in owners.values()}) >= 2, f"all scenes on one replica: {owners}"
    assert cluster.metrics_sum("photonmap_builds_finished_total") == len(ids)
    assert cluster.metrics_sum("photonmap_builds_started_total") == len(ids)
    assert cluster.metrics_sum("photonmap_frames_rendered_total") == 2 * len(ids)
    # The listing (one replica answers it) shows every scene, whoever stored it.
    listed = {s["id"] for s in p.get("/v1/scenes").json()["scenes"]}
    assert set(ids) <= listed
    # A delete through the proxy (to the owner) is seen by every replica.
    assert cluster.proxy.session.delete(f"{p.url}/v1/scenes/{ids[0]}", timeout=30).status_code == 204
    for srv in cluster.replicas.values():
        assert srv.get(f"/v1/scenes/{ids[0]}").status_code == 404


def test_sigkill_of_the_owner_mid_path_fails_over_bit_identical(cluster, cornell_bytes):
    p = cluster.proxy
    sid = upload(p, cornell_bytes, seed=3)
    poses = [{"eye": [0.25 * i - 1.0, 1.0, 3.6], "target": [0.0, 1.0, 0.0]} for i in range(8)]
    r = p.post(f"/v1/scenes/{sid}/paths", json={"poses": poses})
    assert r.status_code in (200, 201), r.text
    pid = r.json()["id"]
    frame = lambda i: p.get(f"/v1/scenes/{sid}/paths/{pid}/frames/{i}", params=SMALL_FRAME)  # noqa: E731

    before = {}
    for i in range(4):
        r = frame(i)
        assert r.status_code == 200, r.text
        before[i] = r.content
    owner = r.headers["X-Photonmap-Replica"]

    # A slower frame in flight on the owner when it is killed.
    in_flight = {}
    slow = threading.Thread(target=lambda: in_flight.update(
        r=p.get(f"/v1/scenes/{sid}/paths/{pid}/frames/4",
                params={**SMALL_FRAME, "width": 160, "height": 160, "spp": 16}, timeout=90)))
    slow.start()
    deadline = time.monotonic() + 30
    while cluster.replicas[owner].get("/healthz").json()["renders_running"] < 1:
        assert time.monotonic() < deadline, "the slow frame never started on the owner"
        time.sleep(0.01)
    t_kill = time.monotonic()
    cluster.replicas[owner].proc.send_signal(signal.SIGKILL)
    cluster.replicas[owner].proc.wait(timeout=10)

    first = frame(5)
    failover_s = time.monotonic() - t_kill
    assert first.status_code == 200, first.text
    assert first.headers["X-Photonmap-Replica"] != owner
    slow.join(90)
    # The request in flight was retried by the proxy on another replica.
    assert in_flight["r"].status_code == 200, in_flight["r"].text
    assert in_flight["r"].headers["X-Photonmap-Replica"] != owner
    # Frames from the new owner are bit-identical to the old owner's.
    for i in range(4):
        r = frame(i)
        assert r.status_code == 200 and r.headers["X-Photonmap-Replica"] != owner
        assert r.content == before[i], f"frame {i} differs after failover"
    for i in range(6, 8):
        assert frame(i).status_code == 200
    print(f"failover: first frame from another replica {failover_s:.2f} s after SIGKILL")


def test_sigterm_drains_reports_not_ready_and_finishes_its_frames(cluster, cornell_bytes):
    p = cluster.proxy
    sid = upload(p, cornell_bytes, seed=4)
    r = p.get(f"/v1/scenes/{sid}/frame", params=SMALL_FRAME)
    owner = r.headers["X-Photonmap-Replica"]
    srv = cluster.replicas[owner]
    result = {}
    t = threading.Thread(target=lambda: result.update(r=p.get(
        f"/v1/scenes/{sid}/frame", params={**SMALL_FRAME, "width": 224, "height": 224, "spp": 16}, timeout=90)))
    t.start()
    deadline = time.monotonic() + 30
    while srv.get("/healthz").json()["renders_running"] < 1:
        assert time.monotonic() < deadline
        time.sleep(0.01)
    srv.session.close()
    srv.proc.send_signal(signal.SIGTERM)
    # The signal is taken by photonmapd's main thread; /healthz turns 503 then,
    # while the frame is still rendering.
    deadline = time.monotonic() + 5
    while (health := srv.get("/healthz")).status_code == 200:
        assert time.monotonic() < deadline, "/healthz still 200 five seconds after SIGTERM"
        time.sleep(0.02)
    assert health.status_code == 503 and health.json()["status"] == "draining"
    assert t.is_alive(), "the frame finished before the drain could be observed"
    p.wait_states({owner: False})
    # New frames go elsewhere while the drained replica finishes its own.
    other = p.get(f"/v1/scenes/{sid}/frame", params=SMALL_FRAME)
    assert other.status_code == 200 and other.headers["X-Photonmap-Replica"] != owner
    t.join(90)
    assert result["r"].status_code == 200 and result["r"].headers["X-Photonmap-Replica"] == owner
    assert srv.proc.wait(timeout=30) == 0


def _synthetic_ids(n: int) -> list[str]:
    return [hashlib.sha256(f"scene-{i}".encode()).hexdigest()[:16] for i in range(n)]


def test_a_fourth_replica_moves_about_a_quarter_of_the_scenes(cluster, cornell_bytes):
    real = [upload(cluster.proxy, cornell_bytes, seed=s) for s in (11, 12)]
    # Routing sees only the path: a 404 for an unknown id comes back from its
    # owner as well, so many ids measure the ring without uploading each.
    ids = real + _synthetic_ids(398)

    def owners(proxy):
        return {sid: proxy.get(f"/v1/scenes/{sid}/paths/0000000000000000").headers["X-Photonmap-Replica"]
                for sid in ids}

    three = owners(cluster.proxy)
    assert set(three.values()) == {"pm1", "pm2", "pm3"}
    cluster.add_replica()
    four = owners(cluster.start_proxy())
    moved = [sid for sid in ids if three[sid] != four[sid]]
    fraction = len(moved) / len(ids)
    # Consistent hashing: only scenes the new replica takes move.
    assert all(four[sid] == "pm4" for sid in moved)
    assert 0.15 <= fraction <= 0.35, f"{fraction:.3f} of the scenes moved"
    print(f"moved fraction with a 4th replica: {fraction:.3f} ({len(moved)}/{len(ids)})")


def test_tiles_fetched_in_parallel_assemble_the_whole_frame_bit_for_bit(cluster, cornell_bytes):
    p = cluster.proxy
    sid = upload(p, cornell_bytes, seed=5)
    settings = {"spp": 2, "gather_rays": 2, "wait": 60}
    whole = p.get(f"/v1/scenes/{sid}/frame", params={**settings, "width": 96, "height": 80})
    assert whole.status_code == 200, whole.text
    w, h, c, pixels = png_codec.decode(whole.content)
    try:  # photonmapd's PNG (stb, any row filter) decoded independently, where Pillow exists
        from PIL import Image
        assert Image.open(io.BytesIO(whole.content)).convert("RGB" if c == 3 else "RGBA").tobytes() == pixels
    except ImportError:
        pass
    tiled = render_tiled(Client(p.url), sid, width=96, height=80, tile=32, workers=6, **settings)
    assert (tiled.width, tiled.height, tiled.channels) == (w, h, c)
    assert tiled.pixels == pixels, "the assembled tiles differ from the whole frame"
    assert len(tiled.tiles) == 9
    # And through our own encoder the bytes round-trip.
    assert png_codec.decode(tiled.png())[3] == pixels
    print("tiles per replica:", tiled.by_replica())


def test_concurrent_writers_of_one_id_on_every_replica(cluster, cornell_bytes):
    """The same upload sent to all three replicas at once (not through the
    proxy): every one succeeds, one copy is stored, no temporary is left."""
    results = []
    lock = threading.Lock()

    def post(srv):
        r = srv.post("/v1/scenes", data=cornell_bytes, params={"global_photons": 5_000, "caustic_photons": 10_000,
                                                              "seed": 77},
                     headers={"Content-Type": "model/gltf+json"})
        with lock:
            results.append(r)

    threads = [threading.Thread(target=post, args=(srv,)) for srv in cluster.replicas.values() for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(60)
    assert len(results) == 6 and all(r.status_code in (200, 202) for r in results), [r.text for r in results]
    ids = {r.json()["id"] for r in results}
    assert len(ids) == 1
    sid = ids.pop()
    scenes = cluster.data / "scenes"
    assert [p.name for p in scenes.iterdir() if not p.name.startswith(".")] == [sid]
    assert [p for p in scenes.rglob("*") if ".tmp-" in p.name or ".trash-" in p.name] == []
    assert (scenes / sid / "scene.bin").read_bytes() == cornell_bytes
    # Every replica serves it (each builds its own maps when asked directly).
    for srv in cluster.replicas.values():
        assert srv.get(f"/v1/scenes/{sid}/frame", params={**SMALL_FRAME, "width": 16, "height": 16}).status_code == 200

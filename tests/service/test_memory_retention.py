"""With a 20 MB cache budget, builds that evict each other would grow RSS
while the cache holds far less: glibc keeps freed memory, though the
allocator's own numbers (mallinfo2, on /metrics) show the bytes in use stay
at the cache's size. photonmapd calls malloc_trim on eviction, so RSS stays
near the bytes in use; this test asserts both: no growth of the bytes in use,
and RSS within a stated margin of them."""

from __future__ import annotations

from hostile import MiB, current_rss, peak_rss

BUILDS = 12
MARGIN = 48 * MiB  # RSS above the heap in use (code, stacks, TBB, unreturned pages)


def test_evictions_return_memory(start_server, cornell_bytes):
    srv = start_server("--cache-bytes", "20M", "--quota-builds", "100")
    in_use = []
    for seed in range(BUILDS):
        r = srv.upload(cornell_bytes, {"global_photons": 100_000, "caustic_photons": 300_000, "seed": seed})
        assert r.status_code == 202, r.text
        srv.wait_ready(r.json()["id"], timeout=120)
        m = srv.metrics()
        in_use.append(m["photonmap_malloc_in_use_bytes"])
    rss = current_rss(srv)
    m = srv.metrics()
    print(f"{BUILDS} builds, 20 MB budget: RSS {rss / MiB:.1f} MiB, heap in use {in_use[-1] / MiB:.1f} MiB "
          f"(after the first: {in_use[0] / MiB:.1f}), cache {m['photonmap_cache_bytes'] / MiB:.1f} MiB, "
          f"peak {peak_rss(srv) / MiB:.1f} MiB, evictions {m['photonmap_cache_evictions_total']:.0f}")
    assert m["photonmap_cache_evictions_total"] >= BUILDS - 2
    assert in_use[-1] < in_use[0] + 8 * MiB, "bytes in use grow with builds: a leak"
    assert rss - in_use[-1] < MARGIN, f"RSS {rss / MiB:.0f} MiB vs {in_use[-1] / MiB:.0f} MiB in use"

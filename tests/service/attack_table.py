"""The attacks of the hostile-tenants hardening, each against a fresh
photonmapd on 127.0.0.1: prints one row per attack with the answer, the
server's peak RSS and the time taken. Run it against two builds to compare:

    python3 tests/service/attack_table.py --photonmapd build/service/photonmapd [--only decode,exr]

Every loop is bounded in count and time; servers bind 127.0.0.1 only."""

from __future__ import annotations

import argparse
import concurrent.futures
import os
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import requests  # noqa: E402

from gltf_inputs import instanced_mesh, to_bytes  # noqa: E402
from hostile import MiB, address, connect, peak_rss, raw_request, read_response  # noqa: E402
from hostile_images import lightless_with_environment, lying_exr, png, rle_hdr, textured_quad  # noqa: E402
from photonmapd_process import Photonmapd, find_scene  # noqa: E402

TOKENS = {"a": "token-of-tenant-a-0123456789", "b": "token-of-tenant-b-9876543210"}
SMALL = {"global_photons": 20_000, "caustic_photons": 50_000}
ROWS: list[tuple[str, str, str, str]] = []


def row(name: str, status: str, peak: float | None, seconds: float) -> None:
    ROWS.append((name, status, "-" if peak is None else f"{peak / MiB:.0f}", f"{seconds:.2f}"))
    print(f"{name:38s} {status:34s} {ROWS[-1][2]:>7s} MiB {ROWS[-1][3]:>7s} s", flush=True)


class Server:
    def __init__(self, binary, *flags, tokens=False, data_dir=None):
        self.tmp = tempfile.TemporaryDirectory(prefix="attack-")
        args = ["--quiet", *flags]
        if tokens:
            f = Path(self.tmp.name) / "tokens.txt"
            f.write_text("".join(f"{t} {n}\n" for n, t in TOKENS.items()))
            args = ["--auth-tokens", str(f), *args]
        self.srv = Photonmapd(binary, data_dir or Path(self.tmp.name) / "data", *args, log_dir=Path(self.tmp.name))

    def __enter__(self):
        return self.srv.start()

    def __exit__(self, *exc):
        try:
            self.srv.stop(timeout=20)
        except Exception:
            self.srv.kill()
        self.tmp.cleanup()


def hdr(tenant):
    return {"Authorization": f"Bearer {TOKENS[tenant]}"} if tenant else {}


def upload_and_wait(srv, body, ctype, params, tenant=None, wait=40.0):
    t0 = time.monotonic()
    r = requests.post(srv.url + "/v1/scenes", data=body, params=params, timeout=120,
                      headers={"Content-Type": ctype, **hdr(tenant)})
    status = str(r.status_code)
    if r.status_code in (200, 202):
        sid = r.json()["id"]
        deadline = time.monotonic() + wait
        while time.monotonic() < deadline:
            s = requests.get(f"{srv.url}/v1/scenes/{sid}", headers=hdr(tenant), timeout=60).json()
            if s["status"] in ("ready", "failed"):
                status += f", then {s['status']}"
                if s["status"] == "ready":
                    status += f" ({s['bytes']['scene'] / MiB:.0f} MiB)"
                break
            time.sleep(0.2)
        else:
            status += ", still building"
    return status, time.monotonic() - t0


def attack_decode(binary):
    with Server(binary) as srv:
        st, dt = upload_and_wait(srv, textured_quad(png(8192, 8192)), "model/gltf-binary", SMALL)
        row("1 decode bomb 8192^2 PNG x3 slots", st, peak_rss(srv), dt)


def attack_images(binary):
    cases = [("2 EXR 10 KB claiming 16384^2", lightless_with_environment(lying_exr(16384, 16384))),
             ("2 RLE HDR 4.2 MB 16384x4096", lightless_with_environment(rle_hdr(16384, 4096))),
             ("2 PNG 1.7 KB claiming 8192^2", textured_quad(png(8192, 8192, rows=4), ("baseColorTexture",)))]
    for name, body in cases:
        with Server(binary) as srv:
            st, dt = upload_and_wait(srv, body, "model/gltf-binary", SMALL)
            row(name, st, peak_rss(srv), dt)


def attack_quota_race(binary, cornell):
    with Server(binary, "--quota-scenes", "3", "--quota-builds", "2", tokens=True) as srv:
        t0 = time.monotonic()
        params = [{"global_photons": 3_000_000, "caustic_photons": 0, "seed": s} for s in range(12)]

        def post(p):
            return requests.post(srv.url + "/v1/scenes", data=cornell, params=p, timeout=120,
                                 headers={"Content-Type": "model/gltf+json", **hdr("a")}).status_code

        with concurrent.futures.ThreadPoolExecutor(12) as pool:
            codes = list(pool.map(post, params))
        stored = len([p for p in (srv.data_dir / "scenes").iterdir() if p.is_dir() and not p.name.startswith(".")])
        row("3 12 racing uploads, quota 3/2", f"{codes.count(202)}x202 {codes.count(429)}x429, {stored} stored",
            peak_rss(srv), time.monotonic() - t0)


def attack_duplicate(binary, cornell):
    with Server(binary, tokens=True) as srv:
        a = requests.post(srv.url + "/v1/scenes", data=cornell, params={**SMALL, "name": "alpha-secret"},
                          headers={"Content-Type": "model/gltf+json", **hdr("a")}, timeout=60)
        sid = a.json()["id"]
        deadline = time.monotonic() + 60
        while requests.get(f"{srv.url}/v1/scenes/{sid}", headers=hdr("a"), timeout=60).json()["status"] != "ready":
            if time.monotonic() > deadline:
                break
            time.sleep(0.1)
        t0 = time.monotonic()
        b = requests.post(srv.url + "/v1/scenes", data=cornell, params={**SMALL, "name": "beta"},
                          headers={"Content-Type": "model/gltf+json", **hdr("b")}, timeout=60)
        dt = time.monotonic() - t0
        j = b.json()
        row("4 B uploads A's bytes", f"{b.status_code} {j['status']} name={j['name']} timings={'timings' in j}",
            peak_rss(srv), dt)


def attack_paths(binary, cornell):
    with Server(binary, tokens=True) as srv:
        sid = requests.post(srv.url + "/v1/scenes", data=cornell, params=SMALL, timeout=60,
                            headers={"Content-Type": "model/gltf+json", **hdr("a")}).json()["id"]
        with open(f"/proc/{srv.proc.pid}/status") as f:
            rss0 = next(int(l.split()[1]) * 1024 for l in f if l.startswith("VmRSS"))
        t0 = time.monotonic()
        codes = []
        for i in range(200):
            poses = [{"eye": [0.001 * k, 1.0, 3.4 + i], "target": [0.0, 1.0, 0.0]} for k in range(10_000)]
            codes.append(requests.post(f"{srv.url}/v1/scenes/{sid}/paths", json={"poses": poses}, headers=hdr("a"),
                                       timeout=60).status_code)
            if time.monotonic() - t0 > 300 or codes.count(429) >= 5:
                break
        with open(f"/proc/{srv.proc.pid}/status") as f:
            rss1 = next(int(l.split()[1]) * 1024 for l in f if l.startswith("VmRSS"))
        stored = sum(p.stat().st_size for p in (srv.data_dir / "scenes" / sid / "paths").iterdir())
        row("5 200 paths of 10k frames", f"{codes.count(201)}x201 {codes.count(429)}x429, "
            f"{stored / MiB:.0f} MiB, RSS +{(rss1 - rss0) / MiB:.0f}", peak_rss(srv), time.monotonic() - t0)


def attack_bodies(binary):
    with Server(binary, "--max-body-bytes", "48M") as srv:
        size = 48 * MiB
        head = (f"POST /v1/scenes HTTP/1.1\r\nHost: x\r\nContent-Type: model/gltf+json\r\n"
                f"Content-Length: {size}\r\n\r\n").encode()
        codes, lat = [], []

        def client():
            try:
                with connect(srv, timeout=60) as s:
                    s.sendall(head)
                    block = b" " * MiB
                    try:
                        for _ in range(48):
                            s.sendall(block)
                    except OSError:
                        pass
                    codes.append(read_response(s, timeout=60)[0])
            except OSError:
                codes.append(-1)

        t0 = time.monotonic()
        threads = [threading.Thread(target=client, daemon=True) for _ in range(32)]
        for t in threads:
            t.start()
        for _ in range(10):
            h0 = time.monotonic()
            raw_request(srv, b"GET /healthz HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n", timeout=20)
            lat.append(time.monotonic() - h0)
            time.sleep(0.1)
        for t in threads:
            t.join(120)
        row("6 32 x 48 MiB bodies at once", f"{codes.count(503)}x503, healthz max {max(lat):.2f} s",
            peak_rss(srv), time.monotonic() - t0)


def attack_second_daemon(binary):
    with Server(binary) as srv:
        _, port = address(srv)
        with tempfile.TemporaryDirectory() as d:
            t0 = time.monotonic()
            p = subprocess.Popen([str(binary), "--host", "127.0.0.1", "--port", str(port), "--data-dir", d,
                                  "--no-web", "--quiet"], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
            try:
                out, _ = p.communicate(timeout=5)
                status = f"exit {p.returncode}"
            except subprocess.TimeoutExpired:
                p.terminate()
                out, _ = p.communicate(timeout=10)
                status = "kept running" + (", said listening" if b"listening" in out else "")
            row("7 second daemon on the port", status, None, time.monotonic() - t0)


def attack_pipelining(binary):
    with Server(binary) as srv:
        with connect(srv) as s:
            t0 = time.monotonic()
            s.sendall(b"GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n" * 3)
            got = 0
            try:
                while got < 3:
                    read_response(s, timeout=6)
                    got += 1
            except (TimeoutError, ConnectionError, OSError):
                pass
            row("8 3 pipelined requests", f"{got} of 3 answered", peak_rss(srv), time.monotonic() - t0)


def attack_light(binary):
    with Server(binary) as srv:
        doc = instanced_mesh(8, 1)
        doc["extensions"]["KHR_lights_punctual"]["lights"][0]["intensity"] = 3e38
        st, dt = upload_and_wait(srv, to_bytes(doc), "model/gltf+json", SMALL)
        row("9 light intensity 3e38", st, peak_rss(srv), dt)


def attack_name(binary, cornell):
    with Server(binary) as srv:
        t0 = time.monotonic()
        r = requests.post(f"{srv.url}/v1/scenes?name=%ff%fe&global_photons=20000&caustic_photons=50000",
                          data=cornell, headers={"Content-Type": "model/gltf+json"}, timeout=60)
        loads = srv.metric("photonmap_scene_loads_total")
        row("10 name=%ff%fe", f"{r.status_code}, {loads:.0f} load(s)", peak_rss(srv), time.monotonic() - t0)


def attack_owners_full(binary, cornell):
    data = Path(tempfile.mkdtemp(prefix="attack-full-"))
    if subprocess.run(["mount", "-t", "tmpfs", "-o", "size=4m", "tmpfs", str(data)], capture_output=True).returncode:
        row("11 disk full at the owners file", "skipped (no tmpfs)", None, 0.0)
        return
    try:
        with Server(binary, tokens=True, data_dir=data) as srv:
            post = lambda: requests.post(srv.url + "/v1/scenes", data=cornell, params=SMALL, timeout=60,  # noqa: E731
                                         headers={"Content-Type": "model/gltf+json", **hdr("a")})
            sid = post().json()["id"]
            sizes = [(data / "scenes" / sid / f).stat().st_size for f in ("scene.bin", "scene.json")]
            requests.delete(f"{srv.url}/v1/scenes/{sid}", headers=hdr("a"), timeout=60)
            filler = data / "filler"
            fd = os.open(filler, os.O_WRONLY | os.O_CREAT, 0o644)
            try:
                for _ in range(10_000):
                    os.write(fd, b"\0" * 4096)
            except OSError:
                pass
            os.close(fd)
            os.truncate(filler, filler.stat().st_size - sum((s + 4095) // 4096 * 4096 for s in sizes))
            t0 = time.monotonic()
            r = post()
            filler.unlink()
            orphans = [p.name for p in (data / "scenes").iterdir()
                       if p.is_dir() and not p.name.startswith(".") and not (p / "paths" / "owners").exists()]
            row("11 disk full at the owners file", f"{r.status_code}, {len(orphans)} orphan dir(s)", peak_rss(srv),
                time.monotonic() - t0)
    finally:
        subprocess.run(["umount", "-l", str(data)], capture_output=True)


def attack_framing(binary):
    with Server(binary) as srv:
        t0 = time.monotonic()
        head = (b"POST /v1/scenes HTTP/1.1\r\nHost: x\r\nContent-Type: model/gltf+json\r\n"
                b"Transfer-Encoding : chunked\r\n\r\n")
        try:
            st = raw_request(srv, head, b"5\r\nhello\r\n0\r\n\r\n")[0]
        except (TimeoutError, ConnectionError) as e:
            st = type(e).__name__
        head2 = (b"POST /v1/scenes HTTP/1.1\r\nHost: x\r\nContent-Type: model/gltf+json\r\n"
                 b"Transfer-Encoding: identity\r\nTransfer-Encoding: chunked\r\n\r\n")
        try:
            st2 = raw_request(srv, head2, b"5\r\nhello\r\n0\r\n\r\n")[0]
        except (TimeoutError, ConnectionError) as e:
            st2 = type(e).__name__
        row("12 TE with space / TE twice", f"{st} / {st2}", peak_rss(srv), time.monotonic() - t0)


def attack_ops(binary, cornell):
    with Server(binary, tokens=True) as srv:
        sid = requests.post(srv.url + "/v1/scenes", data=cornell, params=SMALL, timeout=60,
                            headers={"Content-Type": "model/gltf+json", **hdr("a")}).json()["id"]
        h = requests.get(srv.url + "/healthz", timeout=10).json()
        m = requests.get(srv.url + "/metrics", headers=hdr("b"), timeout=10).status_code
        theirs, nobodys = [], []
        with connect(srv) as s:
            for rnd in range(10):
                for path, out in ((f"/v1/scenes/{sid}", theirs), ("/v1/scenes/0123456789abcdef", nobodys)):
                    for _ in range(40):
                        t0 = time.perf_counter()
                        s.sendall(f"GET {path} HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer {TOKENS['b']}\r\n\r\n"
                                  .encode())
                        read_response(s)
                        if rnd:
                            out.append(time.perf_counter() - t0)
        d = (statistics.median(theirs) - statistics.median(nobodys)) * 1e6
        row("13 healthz keys / tenant reads /metrics", f"{len(h)} keys / {m}", None, 0.0)
        row("13 404 theirs - unknown (median)", f"{d:+.0f} us", None, 0.0)


ATTACKS = {
    "decode": lambda b, c: attack_decode(b), "images": lambda b, c: attack_images(b),
    "race": attack_quota_race, "duplicate": attack_duplicate, "paths": attack_paths,
    "bodies": lambda b, c: attack_bodies(b), "second": lambda b, c: attack_second_daemon(b),
    "pipeline": lambda b, c: attack_pipelining(b), "light": lambda b, c: attack_light(b), "name": attack_name,
    "owners": attack_owners_full, "framing": lambda b, c: attack_framing(b), "ops": attack_ops,
}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--photonmapd", required=True)
    ap.add_argument("--only", default="", help="comma-separated attack names: " + ",".join(ATTACKS))
    args = ap.parse_args()
    cornell = find_scene("cornell-glass").read_bytes()
    for name, attack in ATTACKS.items():
        if args.only and name not in args.only.split(","):
            continue
        try:
            attack(args.photonmapd, cornell)
        except Exception as e:  # one attack's failure is a row, not the end of the table
            row(name, f"error: {type(e).__name__}: {str(e)[:60]}", None, 0.0)
    print("\n| attack | answer | peak RSS MiB | s |\n|---|---|---|---|")
    for r in ROWS:
        print("| " + " | ".join(r) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())

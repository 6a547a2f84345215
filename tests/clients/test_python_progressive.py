"""photonmap_client's progressive frames: the multipart parser alone, then
Client.frames_progressive, quality="converge" and the CLI's --progressive
against a real photonmapd (conftest starts it on 127.0.0.1)."""

from __future__ import annotations

import time

import pytest

from conftest import SMALL_FRAME
from photonmap_client import Client
from photonmap_client.cli import main as cli_main, png_size
from photonmap_client.client import iter_multipart, multipart_boundary


def feed(data: bytes, size: int):
    chunks = [data[i:i + size] for i in range(0, len(data), size)]
    return lambda: chunks.pop(0) if chunks else b""


@pytest.mark.parametrize("size", [1, 7, 1 << 16])
def test_iter_multipart_any_chunking(size):
    body = (b"--B\r\nContent-Type: image/png\r\nContent-Length: 5\r\nX-Photonmap-Pass: 1\r\n\r\n--B--\r\n"
            b"--B\r\nContent-Type: image/png\r\nX-Photonmap-Pass: 2\r\n\r\nabc\r\n"
            b"--B--\r\n")
    got = list(iter_multipart(feed(body, size), "B"))
    # A body may hold the delimiter's text: its Content-Length says where it ends.
    assert got == [({"content-type": "image/png", "content-length": "5", "x-photonmap-pass": "1"}, b"--B--"),
                   ({"content-type": "image/png", "x-photonmap-pass": "2"}, b"abc")]


def test_iter_multipart_truncated_stream_ends_quietly():
    assert list(iter_multipart(feed(b"--B\r\nContent-Length: 10\r\n\r\nabc", 4), "B")) == []


def test_multipart_boundary():
    assert multipart_boundary('multipart/x-mixed-replace; boundary="pm-1"') == "pm-1"
    with pytest.raises(Exception):
        multipart_boundary("image/png")


def test_frames_progressive_yields_refinements(client, ready_scene):
    frames = []
    gen = client.frames_progressive(ready_scene["id"], max_passes=4, time_budget=60, **SMALL_FRAME)
    for f in gen:
        frames.append(f)
        assert len(frames) <= 4
    assert len(frames) >= 2
    assert [f.passes for f in frames] == sorted({f.passes for f in frames})
    assert frames[0].passes == 1 and frames[-1].passes == 4
    assert all(png_size(f.data) == (SMALL_FRAME["width"], SMALL_FRAME["height"]) for f in frames)
    assert all(f.error is not None and f.error > 0 for f in frames)
    assert [f.last for f in frames] == [False] * (len(frames) - 1) + [True]
    assert frames[-1].stopped_by == "max_passes"
    assert frames[-1].elapsed_seconds >= frames[0].elapsed_seconds
    assert frames[0].cache == "hit"


def test_closing_the_generator_stops_the_passes(server, ready_scene):
    c = Client(server.url, timeout=60)
    before = c.metrics().get("photonmap_progressive_abandoned_total", 0.0)
    gen = c.frames_progressive(ready_scene["id"], time_budget=120, **SMALL_FRAME)
    first = next(gen)
    assert first.passes == 1
    gen.close()
    deadline = time.monotonic() + 60
    while c.metrics().get("photonmap_progressive_abandoned_total", 0.0) < before + 1:
        assert time.monotonic() < deadline, "the server never saw the stream closed"
        time.sleep(0.1)


def test_converge_frame(client, ready_scene):
    f = client.frame(ready_scene["id"], quality="converge", max_passes=2, **SMALL_FRAME)
    assert f.passes == 2 and f.stopped_by == "max_passes"
    with pytest.raises(ValueError):
        client.frame(ready_scene["id"], quality="best")
    with pytest.raises(ValueError):
        next(client.frames_progressive(ready_scene["id"], quality="converge"))


def test_cli_progressive(server, ready_scene, tmp_path, capsys):
    out = tmp_path / "live.png"
    rc = cli_main(["--server", server.url, "render", ready_scene["id"], "--out", str(out), "--progressive",
                   "--max-passes", "3", "--progressive-dir", str(tmp_path / "passes"),
                   "--width", "32", "--height", "32", "--spp", "1"])
    assert rc == 0
    assert png_size(out.read_bytes()) == (32, 32)
    kept = sorted(p.name for p in (tmp_path / "passes").iterdir())
    assert kept[0] == "pass_0001.png" and kept[-1] == "pass_0003.png", kept
    err = capsys.readouterr().err
    assert "pass 1: error" in err and "stopped by max_passes" in err

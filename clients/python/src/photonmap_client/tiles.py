"""One big frame from tiles rendered in parallel, e.g. across the replicas
behind a proxy: each tile is ``GET /v1/scenes/{id}/frame?region=x0,y0,x1,y1``
with the whole frame's width and height, so its pixels are bit-identical to
those pixels of the whole frame, and the assembled image equals the frame a
single request would return (PNG pixels compared after decoding)."""

from __future__ import annotations

import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

from . import png_codec
from .client import Client, frame_params


@dataclass
class Tile:
    region: tuple[int, int, int, int]  # x0, y0, x1, y1
    bytes: int                         # PNG bytes received
    seconds: float                     # wall time of the request
    replica: str | None                # X-Photonmap-Replica (set by deploy/haproxy)
    cache: str | None                  # hit | miss


@dataclass
class TiledFrame:
    width: int
    height: int
    channels: int
    pixels: bytes                      # rows top to bottom
    tiles: list[Tile] = field(default_factory=list)
    seconds: float = 0.0

    def png(self) -> bytes:
        return png_codec.encode(self.width, self.height, self.channels, self.pixels)

    def save(self, path) -> None:
        with open(path, "wb") as f:
            f.write(self.png())

    def by_replica(self) -> dict[str, dict[str, int]]:
        """replica -> {"tiles", "pixels", "bytes"}: how the work and the bytes split."""
        out: dict[str, dict[str, int]] = {}
        for t in self.tiles:
            d = out.setdefault(t.replica or "?", {"tiles": 0, "pixels": 0, "bytes": 0})
            d["tiles"] += 1
            d["pixels"] += (t.region[2] - t.region[0]) * (t.region[3] - t.region[1])
            d["bytes"] += t.bytes
        return out


def tile_regions(width: int, height: int, tile: int) -> list[tuple[int, int, int, int]]:
    """Row-major tiles of at most tile x tile pixels covering the frame."""
    if width < 1 or height < 1 or tile < 1:
        raise ValueError("width, height and tile must be positive")
    return [(x, y, min(x + tile, width), min(y + tile, height))
            for y in range(0, height, tile) for x in range(0, width, tile)]


def render_tiled(client: Client, scene_id: str, *, width: int, height: int, tile: int = 256,
                 workers: int = 4, **params) -> TiledFrame:
    """Fetches every tile (``workers`` at a time) and assembles the PNG frame.
    ``params`` as :meth:`Client.frame` (camera, spp, wait...); not ``format``."""
    if params.get("format", "png") != "png":
        raise ValueError("tiles are assembled from PNG frames")
    query = frame_params(width=width, height=height, **params)

    def fetch(region):
        t0 = time.monotonic()
        f = client._frame(f"/v1/scenes/{scene_id}/frame", {**query, "region": ",".join(map(str, region))})
        return region, f, time.monotonic() - t0

    t0 = time.monotonic()
    regions = tile_regions(width, height, tile)
    with ThreadPoolExecutor(max_workers=max(1, workers)) as pool:
        results = list(pool.map(fetch, regions))
    channels = None
    canvas = bytearray()
    tiles: list[Tile] = []
    for (x0, y0, x1, y1), frame, seconds in results:
        w, h, c, px = png_codec.decode(frame.data)
        if (w, h) != (x1 - x0, y1 - y0):
            raise ValueError(f"tile {x0},{y0},{x1},{y1} came back {w}x{h}")
        if channels is None:
            channels = c
            canvas = bytearray(width * height * c)
        elif c != channels:
            raise ValueError("tiles differ in channel count")
        for row in range(h):
            dst = ((y0 + row) * width + x0) * c
            canvas[dst:dst + w * c] = px[row * w * c:(row + 1) * w * c]
        tiles.append(Tile((x0, y0, x1, y1), len(frame.data), seconds,
                          frame.headers.get("x-photonmap-replica"), frame.cache))
    return TiledFrame(width, height, channels or 3, bytes(canvas), tiles, time.monotonic() - t0)

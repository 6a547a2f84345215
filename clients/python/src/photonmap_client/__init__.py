"""Client library and CLI for photonmapd, the photon-mapping render service.

    from photonmap_client import Client
    c = Client("http://127.0.0.1:8080")
    up = c.upload_scene("cornell-glass.gltf", global_photons=20_000, caustic_photons=50_000)
    c.wait_ready(up.id)
    c.frame(up.id, width=64, height=64).save("out.png")
    rgb = c.frame(up.id, format="exr").to_numpy()   # float32 (H, W, 3), linear

Standard library only; ``to_numpy()`` needs the ``[numpy]`` extra (numpy +
OpenEXR). The HTTP contract is docs/api.md of the photonmap repository.
"""

__version__ = "0.1.0"

from .errors import (ApiError, BadRequest, BuildFailed, BuildTimeout, Conflict,  # noqa: E402
                     InternalError, InvalidScene, MethodNotAllowed, NotFound, NotReady,
                     OutOfMemory, PayloadTooLarge, PhotonmapError, QueueFull, RenderTimeout,
                     ServerUnreachable, Unauthorized, UnsupportedMediaType)
from .client import (DEFAULT_SERVER, LAYERS, PHOTON_SETTINGS, RENDER_SETTINGS, Client,  # noqa: E402
                     Frame, Upload, parse_metrics, parse_server_timing)
from .camera_path import orbit_poses, path_body_from_json  # noqa: E402
from .glb_pack import PackError, pack_glb  # noqa: E402
from .tiles import TiledFrame, render_tiled, tile_regions  # noqa: E402

__all__ = [
    "Client", "Frame", "Upload", "DEFAULT_SERVER", "LAYERS", "PHOTON_SETTINGS", "RENDER_SETTINGS",
    "parse_metrics", "parse_server_timing", "orbit_poses", "path_body_from_json",
    "render_tiled", "tile_regions", "TiledFrame",
    "PhotonmapError", "ServerUnreachable", "BuildFailed", "BuildTimeout", "ApiError", "BadRequest",
    "Unauthorized",
    "NotFound", "MethodNotAllowed", "Conflict", "PayloadTooLarge", "UnsupportedMediaType",
    "InvalidScene", "QueueFull", "NotReady", "InternalError", "RenderTimeout", "OutOfMemory", "PackError", "pack_glb",
]

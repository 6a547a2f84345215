"""Images that cost more to decode than they weigh, for the hostile-upload
tests: an honest all-zero PNG of any size (a decode bomb), a PNG whose header
claims more rows than its data holds, an OpenEXR whose header claims a huge
data window over a few kilobytes, and a run-length-encoded Radiance HDR. And
the scenes that carry them: a textured quad whose texture slots share one
image, and a light-less strip with an embedded environment image."""

from __future__ import annotations

import base64
import copy
import struct
import zlib

from gltf_inputs import instanced_mesh, to_glb


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)


def png(width: int, height: int, rows: int | None = None, colour_type: int = 2) -> bytes:
    """An 8-bit all-zero PNG (colour type 2: RGB, 6: RGBA, 0: grey). With
    `rows`, only that many rows are encoded: the header lies about the height."""
    channels = {0: 1, 2: 3, 6: 4}[colour_type]
    row = b"\0" * (1 + width * channels)
    z = zlib.compressobj(9)
    parts = [z.compress(row) for _ in range(height if rows is None else rows)]
    parts.append(z.flush())
    ihdr = struct.pack(">IIBBBBB", width, height, 8, colour_type, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + _chunk(b"IHDR", ihdr) + _chunk(b"IDAT", b"".join(parts)) + _chunk(b"IEND", b"")


def textured_quad(image: bytes, slots: tuple[str, ...] = ("baseColorTexture", "metallicRoughnessTexture",
                                                           "normalTexture")) -> bytes:
    """A GLB: one quad with TEXCOORD_0 and a point light; its material uses one
    glTF texture per slot in `slots`, every texture naming images[0]."""
    doc = instanced_mesh(2, 1)
    data = bytearray(base64.b64decode(doc["buffers"][0]["uri"].split(",", 1)[1]))
    n_vertices = doc["accessors"][0]["count"]
    uv = b"".join(struct.pack("<2f", (i // 2) * 1.0, float(i % 2)) for i in range(n_vertices))
    data += b"\0" * (-len(data) % 4)
    doc["bufferViews"].append({"buffer": 0, "byteOffset": len(data), "byteLength": len(uv)})
    doc["accessors"].append({"bufferView": len(doc["bufferViews"]) - 1, "componentType": 5126,
                             "count": n_vertices, "type": "VEC2"})
    doc["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"] = len(doc["accessors"]) - 1
    data += uv
    data += b"\0" * (-len(data) % 4)
    doc["bufferViews"].append({"buffer": 0, "byteOffset": len(data), "byteLength": len(image)})
    data += image
    doc["images"] = [{"bufferView": len(doc["bufferViews"]) - 1, "mimeType": "image/png"}]
    doc["textures"] = [{"source": 0} for _ in slots]
    material: dict = {"pbrMetallicRoughness": {}}
    for i, slot in enumerate(slots):
        if slot in ("baseColorTexture", "metallicRoughnessTexture"):
            material["pbrMetallicRoughness"][slot] = {"index": i}
        else:
            material[slot] = {"index": i}
    doc["materials"] = [material]
    doc["meshes"][0]["primitives"][0]["material"] = 0
    doc["buffers"][0] = {"byteLength": len(data),
                         "uri": "data:application/octet-stream;base64," + base64.b64encode(bytes(data)).decode()}
    return to_glb(doc)


def lightless_with_environment(image: bytes) -> bytes:
    """A GLB: a strip of quads and no light, lit by the embedded environment image."""
    doc = instanced_mesh(8, 1)
    for key in ("extensionsUsed", "extensions"):
        doc.pop(key)
    doc["nodes"] = doc["nodes"][:1]
    doc["scenes"] = [{"nodes": [0]}]
    d = copy.deepcopy(doc)
    data = base64.b64decode(d["buffers"][0]["uri"].split(",", 1)[1])
    data += b"\0" * (-len(data) % 4)
    d["bufferViews"].append({"buffer": 0, "byteOffset": len(data), "byteLength": len(image)})
    data += image
    d["buffers"][0] = {"byteLength": len(data),
                       "uri": "data:application/octet-stream;base64," + base64.b64encode(data).decode()}
    d["scenes"][0]["extras"] = {"photonmap_environment": {"bufferView": len(d["bufferViews"]) - 1}}
    return to_glb(d)


def _attr(name: str, kind: str, data: bytes) -> bytes:
    return name.encode() + b"\0" + kind.encode() + b"\0" + struct.pack("<i", len(data)) + data


def lying_exr(width: int, height: int) -> bytes:
    """A scanline ZIP-compressed OpenEXR (half R, G, B) whose header claims
    width x height; its line offset table is there, its pixel data is not
    (one empty chunk): a few kilobytes in all."""
    channels = b"".join(c + b"\0" + struct.pack("<iB3xii", 1, 0, 1, 1) for c in (b"B", b"G", b"R")) + b"\0"
    box = struct.pack("<4i", 0, 0, width - 1, height - 1)
    header = (struct.pack("<II", 20000630, 2) + _attr("channels", "chlist", channels) +
              _attr("compression", "compression", b"\x03") + _attr("dataWindow", "box2i", box) +
              _attr("displayWindow", "box2i", box) + _attr("lineOrder", "lineOrder", b"\0") +
              _attr("pixelAspectRatio", "float", struct.pack("<f", 1.0)) +
              _attr("screenWindowCenter", "v2f", struct.pack("<2f", 0.0, 0.0)) +
              _attr("screenWindowWidth", "float", struct.pack("<f", 1.0)) + b"\0")
    chunks = (height + 15) // 16
    data_at = len(header) + 8 * chunks
    table = struct.pack("<Q", data_at) * chunks
    return header + table + struct.pack("<ii", 0, 4) + b"\0\0\0\0"


def rle_hdr(width: int, height: int) -> bytes:
    """A Radiance RGBE image of radiance 1 everywhere, every scanline
    run-length encoded (runs of 127): about 1 KB per 16k-wide row."""
    assert 8 <= width < 32768
    runs = []
    left = width
    while left > 0:
        n = min(127, left)
        runs.append(n)
        left -= n
    line = bytes([2, 2, width >> 8, width & 255])
    for value in (128, 128, 128, 129):  # 0.5 * 2^(129-128) = 1.0
        line += b"".join(bytes([128 + n, value]) for n in runs)
    return f"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y {height} +X {width}\n".encode() + line * height

"""``photonmap-client``: upload scenes, render frames and camera paths from a shell.

Results go to files, the scene id of ``upload`` to stdout (for scripts), and
everything meant for a person (progress, timings, errors) to stderr.
Exit status: 0 done, 1 the server answered an error, 2 bad usage,
3 server unreachable, 4 the build failed or timed out.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import sys
from collections.abc import Sequence

from . import __version__
from .camera_path import (DEFAULT_UP, frame_filename, format_from_filename, orbit_poses, orbit_start,
                          parse_vec3, path_body_from_json)
from .client import DEFAULT_SERVER, FRAME_QUALITIES, LAYERS, Client, Frame
from .errors import ApiError, BuildFailed, BuildTimeout, PhotonmapError, ServerUnreachable
from .glb_pack import PackError
from .progress import ProgressBar

EXIT_OK, EXIT_API, EXIT_USAGE, EXIT_UNREACHABLE, EXIT_BUILD = 0, 1, 2, 3, 4

# (flag, PhotonSettings field, type, help)
_PHOTON_FLAGS = [
    ("--global-photons", "global_photons", int, "photons emitted for the global map"),
    ("--caustic-photons", "caustic_photons", int, "photons emitted for the caustic map"),
    ("--max-depth", "max_depth", int, "bounces after which a photon path stops"),
    ("--global-k", "global_k", int, "nearest photons in the precomputed irradiance"),
    ("--global-radius", "global_radius", float, "global gather radius (fraction of scene diagonal)"),
    ("--irradiance-stride", "irradiance_stride", int, "precompute irradiance at every n-th photon"),
    ("--seed", "seed", int, "photon seed"),
    ("--caustics", "caustics", str, "caustic map: auto|on|off"),
    ("--global-map", "global_map", str, "global map: auto|on|off"),
    ("--quality", "quality", str, "a named quality preset of the server"),
]
_RENDER_FLAGS = [
    ("--width", "width", int, "frame width in pixels"),
    ("--height", "height", int, "frame height in pixels"),
    ("--spp", "spp", int, "camera samples per pixel"),
    ("--gather-rays", "gather_rays", int, "final-gather rays per sample"),
    ("--area-samples", "area_samples", int, "shadow rays per area light per sample"),
    ("--caustic-k", "caustic_k", int, "nearest caustic photons"),
    ("--caustic-radius", "caustic_radius", float, "caustic gather radius (fraction of diagonal)"),
    ("--glossy-samples", "glossy_samples", int, "rays sampling a glossy lobe"),
    ("--max-specular-depth", "max_specular_depth", int, "longest specular chain from the camera"),
    ("--seed", "seed", int, "render seed"),
]
_VECTOR_FLAGS = ("--eye", "--target", "--up")
_NEGATIVE_START = re.compile(r"^-[\d.]")


def _toggle(value: str) -> str:
    if value not in ("auto", "on", "off"):
        raise argparse.ArgumentTypeError(f"expected auto, on or off, got {value!r}")
    return value


def _vec3(value: str):
    try:
        return parse_vec3(value)
    except ValueError as e:
        raise argparse.ArgumentTypeError(str(e)) from None


def _radiance(value: str):
    """``--environment``: one number (grey) or R,G,B, each finite and >= 0."""
    parts = value.split(",")
    try:
        rgb = tuple(float(p) for p in parts) if len(parts) == 3 else (float(value),) * 3
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected R,G,B or one number (a radiance), got {value!r}") from None
    if not all(math.isfinite(c) and c >= 0 for c in rgb):
        raise argparse.ArgumentTypeError(f"radiance components must be finite and >= 0, got {value!r}")
    return rgb


def _positive_int(value: str) -> int:
    try:
        n = int(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {value!r}") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {value!r}")
    return n


def _add_settings(p: argparse.ArgumentParser, flags, title: str) -> None:
    g = p.add_argument_group(title)
    for flag, dest, typ, help_text in flags:
        if dest in ("caustics", "global_map"):
            typ = _toggle
        metavar = {int: "N", float: "F", str: "NAME", _toggle: "auto|on|off"}[typ]
        g.add_argument(flag, dest=f"setting_{dest}", type=typ, metavar=metavar, help=help_text)


def _add_camera(p: argparse.ArgumentParser, with_camera_index: bool) -> None:
    g = p.add_argument_group("camera")
    if with_camera_index:
        g.add_argument("--camera", type=int, metavar="N", help="the scene's camera N (default 0)")
    g.add_argument("--eye", type=_vec3, metavar="X,Y,Z", help="eye position (with --target)")
    g.add_argument("--target", type=_vec3, metavar="X,Y,Z", help="look-at point (with --eye)")
    g.add_argument("--up", type=_vec3, metavar="X,Y,Z", help="up vector (default 0,1,0)")
    g.add_argument("--yfov", type=float, metavar="RAD", help="vertical field of view in radians")


def _add_connection(p: argparse.ArgumentParser, default) -> None:
    g = p.add_argument_group("connection")
    g.add_argument("--server", default=default, metavar="URL",
                   help=f"service URL (default $PHOTONMAP_SERVER or {DEFAULT_SERVER})")
    g.add_argument("--timeout", type=float, default=default, metavar="S",
                   help="seconds per HTTP request (default 120)")
    # A token on the command line would show in `ps`: a file or the environment only.
    g.add_argument("--token-file", default=default, metavar="FILE",
                   help="bearer token for a server with --auth-tokens: the file's first line "
                        "(default $PHOTONMAP_TOKEN)")


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="photonmap-client",
                                description="Client for photonmapd, the photon-mapping render service.")
    _add_connection(p, argparse.SUPPRESS)
    p.set_defaults(server=os.environ.get("PHOTONMAP_SERVER", DEFAULT_SERVER), timeout=120.0, token_file=None)
    p.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    # --server/--timeout also after the command: `photonmap-client render ID --server URL`.
    common = argparse.ArgumentParser(add_help=False)
    _add_connection(common, argparse.SUPPRESS)
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    def command(name: str, help_text: str) -> argparse.ArgumentParser:
        return sub.add_parser(name, help=help_text, description=help_text, parents=[common])

    up = command("upload", "upload a GLB/glTF scene and wait for its photon maps")
    up.add_argument("scene", metavar="SCENE", help="a .glb or self-contained .gltf file")
    _add_settings(up, _PHOTON_FLAGS, "photon settings")
    light = up.add_argument_group("light (part of the scene id)")
    light.add_argument("--environment", type=_radiance, metavar="R,G,B",
                       help="a constant environment light of this radiance around the scene (one number: grey)")
    light.add_argument("--no-default-light", dest="default_light", action="store_false", default=None,
                       help="a scene with no light stays black (default: the server gives it a uniform white "
                            "environment of radiance 1, with a warning)")
    up.add_argument("--name", metavar="NAME",
                    help="the label `scenes` and the web viewer show (default: the file's name)")
    up.add_argument("--no-wait", action="store_true", help="return once uploaded, do not wait for the build")
    up.add_argument("--wait-timeout", type=float, default=600.0, metavar="S",
                    help="give up waiting for the build after S seconds (default 600)")
    up.add_argument("-q", "--quiet", action="store_true", help="no progress bar")

    r = command("render", "render one frame to a PNG or EXR file")
    r.add_argument("id", metavar="ID", help="scene id")
    r.add_argument("--out", required=True, metavar="F.png|F.exr", help="output file; format from extension")
    _add_camera(r, with_camera_index=True)
    r.add_argument("--layer", choices=LAYERS, help="layer of a PNG (default combined; EXR has all)")
    _add_settings(r, _RENDER_FLAGS, "render settings")
    r.add_argument("--wait", type=float, metavar="S", help="seconds the server waits for a build in progress")
    r.add_argument("--target-error", type=float, metavar="E",
                   help="add rounds of samples until the frame's estimated RMSE is at most E")
    r.add_argument("--time-budget", type=float, metavar="S",
                   help="stop before a round of samples would end past S seconds")
    r.add_argument("--estimate", action="store_true",
                   help="print the predicted cost and RMSE of the frame and exit without rendering")
    r.add_argument("--quality", choices=FRAME_QUALITIES,
                   help="a preset of the server as baseline for the render settings; converge: refine by "
                        "progressive passes until --max-passes, --target-error or --time-budget")
    prog = r.add_argument_group("progressive")
    prog.add_argument("--progressive", action="store_true",
                      help="stream refinements (progressive passes), each written over --out as it arrives; "
                           "--time-budget, --max-passes and --target-error bound the passes")
    prog.add_argument("--progressive-dir", metavar="DIR",
                      help="with --progressive: also keep every refinement as DIR/pass_NNNN.EXT")
    prog.add_argument("--max-passes", type=_positive_int, metavar="N", help="stop after N progressive passes")

    pa = command("path", "create a camera path and save its frames")
    pa.add_argument("id", metavar="ID", help="scene id")
    src = pa.add_mutually_exclusive_group(required=True)
    src.add_argument("--keyframes", metavar="JSON",
                     help="keyframes or poses as JSON text or a JSON file (see docs/api.md)")
    src.add_argument("--orbit", type=_positive_int, metavar="N",
                     help="N frames turning the eye about the target (around --up)")
    pa.add_argument("--out-dir", required=True, metavar="DIR", help="folder for frame_NNNN.png")
    pa.add_argument("--frames", type=_positive_int, metavar="N", help="frame count of a keyframed path")
    _add_camera(pa, with_camera_index=False)
    pa.add_argument("--degrees", type=float, default=360.0, help="orbit arc in degrees (default 360)")
    pa.add_argument("--layer", choices=LAYERS, help="layer to save (default combined)")
    pa.add_argument("--format", choices=("png", "exr"), default="png", help="frame format (default png)")
    pa.add_argument("-j", "--jobs", type=_positive_int, default=4, metavar="K",
                    help="frames fetched in parallel (default 4)")
    _add_settings(pa, _RENDER_FLAGS, "render settings")
    pa.add_argument("-q", "--quiet", action="store_true", help="no progress bar")

    st = command("status", "show a scene's build status")
    st.add_argument("id", metavar="ID")
    st.add_argument("--json", action="store_true", help="print the scene resource as JSON")

    de = command("delete", "delete a scene and its cached maps")
    de.add_argument("id", metavar="ID")

    ls = command("scenes", "list the uploaded scenes")
    ls.add_argument("--json", action="store_true", help="print the list as JSON")

    command("health", "check the service is up")
    return p


def normalize_argv(argv: Sequence[str]) -> list[str]:
    """``--eye -1,2,3`` -> ``--eye=-1,2,3``: argparse would read ``-1,2,3`` as a flag."""
    out: list[str] = []
    i = 0
    argv = list(argv)
    while i < len(argv):
        a = argv[i]
        if a in _VECTOR_FLAGS and i + 1 < len(argv) and _NEGATIVE_START.match(argv[i + 1]):
            out.append(f"{a}={argv[i + 1]}")
            i += 2
            continue
        out.append(a)
        i += 1
    return out


def parse_args(argv: Sequence[str] | None = None) -> argparse.Namespace:
    parser = build_parser()
    args = parser.parse_args(normalize_argv(sys.argv[1:] if argv is None else argv))
    # Checks argparse cannot express.
    if args.command == "render":
        try:
            args.format = format_from_filename(args.out)
        except ValueError as e:
            parser.error(str(e))
        if args.camera is not None and (args.eye or args.target):
            parser.error("render: give either --camera or --eye/--target, not both")
        if (args.eye is None) != (args.target is None):
            parser.error("render: --eye and --target go together")
        if args.eye is None and (args.up or args.yfov is not None):
            parser.error("render: --up and --yfov need --eye and --target")
        if args.progressive_dir and not args.progressive:
            parser.error("render: --progressive-dir needs --progressive")
        if args.progressive and args.quality == "converge":
            parser.error("render: --progressive streams the passes; --quality converge answers the last alone")
        if args.max_passes is not None and not (args.progressive or args.quality == "converge"):
            parser.error("render: --max-passes needs --progressive or --quality converge")
    elif args.command == "path":
        if args.keyframes is not None and (args.eye or args.target or args.up or args.yfov is not None):
            parser.error("path: --eye/--target/--up/--yfov shape an --orbit; keyframes carry their own")
        if (args.eye is None) != (args.target is None):
            parser.error("path: --eye and --target go together")
        if args.orbit is not None and args.frames is not None:
            parser.error("path: --frames is for --keyframes; --orbit N sets the frame count")
    return args


def settings_from_args(args: argparse.Namespace) -> dict[str, object]:
    """The ``--flag`` settings the user gave, under their API field names."""
    return {k[len("setting_"):]: v for k, v in vars(args).items() if k.startswith("setting_") and v is not None}


def path_body_from_args(args: argparse.Namespace, scene: dict | None = None) -> dict:
    """The POST /paths body for ``path`` (orbit -> explicit poses).

    An orbit without --eye/--target starts from the scene's camera 0 (from
    ``scene``, the scene resource, when it lists camera poses)."""
    if args.orbit is not None:
        eye0, pivot0, yfov0 = orbit_start(scene)
        return {"poses": orbit_poses(args.orbit, args.eye or eye0, args.target or pivot0, args.up or DEFAULT_UP,
                                     args.yfov if args.yfov is not None else yfov0, args.degrees)}
    return path_body_from_json(args.keyframes, args.frames)


def png_size(data: bytes) -> tuple[int, int] | None:
    """(width, height) from a PNG's IHDR, or None when data is not a PNG."""
    if len(data) < 24 or data[:8] != b"\x89PNG\r\n\x1a\n" or data[12:16] != b"IHDR":
        return None
    return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")


def describe_frame(f: Frame) -> str:
    size = png_size(f.data)
    parts = [f"{size[0]}x{size[1]}" if size else f"{len(f.data)} bytes"]
    if f.cache:
        parts.append(f"maps {f.cache}")
    if f.server_timing:
        parts.append(", ".join(f"{k} {v:.1f} ms" for k, v in f.server_timing.items()))
    if f.error is not None:
        parts.append(f"error {f.error:.4f} (stopped by {f.stopped_by or 'samples'})")
    return "; ".join(parts)


def _err(msg: str) -> None:
    print(f"photonmap-client: {msg}", file=sys.stderr)


# -- commands -------------------------------------------------------------------------
def cmd_upload(c: Client, args) -> int:
    up = c.upload_scene(args.scene, name=args.name, environment=args.environment,
                        default_light=args.default_light, **settings_from_args(args))
    scene = up.scene
    if not args.quiet:
        print(f"{'uploaded' if up.created else 'already uploaded'}: {up.id}", file=sys.stderr)
    if not args.no_wait:
        bar = ProgressBar(enabled=not args.quiet)

        def on_progress(s: dict) -> None:
            status = s.get("status", "?")
            label = s.get("phase") or status if status == "building" else status
            bar.update(float(s.get("progress") or (1.0 if status == "ready" else 0.0)), label)

        try:
            scene = c.wait_ready(up.id, timeout=args.wait_timeout, on_progress=on_progress)
        finally:
            bar.finish()
        if not args.quiet:
            print(summarize_scene(scene), file=sys.stderr)
    print(up.id)
    return EXIT_OK


def cmd_render(c: Client, args) -> int:
    params = dict(camera=args.camera, eye=args.eye, target=args.target, up=args.up, yfov=args.yfov,
                  target_error=args.target_error, time_budget=args.time_budget, quality=args.quality,
                  max_passes=args.max_passes, **settings_from_args(args))
    try:
        e = c.estimate(args.id, **params)
        print(f"estimate: frame {e['frame_seconds']:.2f} s, RMSE {e['rmse']:.4f}"
              f"{' (calibrated by this scene)' if e.get('calibrated') else ''}; build {e['build_seconds']:.2f} s"
              f"{' (maps ready)' if e.get('maps_ready') else ''}", file=sys.stdout if args.estimate else sys.stderr)
    except ApiError:
        if args.estimate:
            raise
    if args.estimate:
        return EXIT_OK
    if args.progressive:
        return render_progressive(c, args, params)
    f = c.frame(args.id, layer=args.layer, format=args.format, wait=args.wait, **params)
    f.save(args.out)
    print(f"wrote {args.out} ({describe_frame(f)})", file=sys.stderr)
    return EXIT_OK


def _write_over(path: str, data: bytes) -> None:
    """Replaces `path` whole (a viewer watching it never reads half an image)."""
    tmp = f"{path}.part"
    with open(tmp, "wb") as f:
        f.write(data)
    os.replace(tmp, path)


def render_progressive(c: Client, args, params: dict) -> int:
    if args.progressive_dir:
        os.makedirs(args.progressive_dir, exist_ok=True)
    last = None
    for f in c.frames_progressive(args.id, layer=args.layer, format=args.format, wait=args.wait, **params):
        _write_over(args.out, f.data)
        if args.progressive_dir:
            f.save(os.path.join(args.progressive_dir, f"pass_{f.passes or 0:04d}.{args.format}"))
        err = f"{f.error:.4f}" if f.error is not None else "?"
        elapsed = f"{f.elapsed_seconds:.2f} s" if f.elapsed_seconds is not None else "?"
        print(f"pass {f.passes}: error {err}, {elapsed}"
              f"{f'; stopped by {f.stopped_by}' if f.stopped_by else ''}", file=sys.stderr)
        last = f
    if last is None:
        _err("the stream ended before its first refinement")
        return EXIT_API
    print(f"wrote {args.out} ({describe_frame(last)})", file=sys.stderr)
    return EXIT_OK


def cmd_path(c: Client, args) -> int:
    scene = c.scene(args.id) if args.orbit is not None and args.eye is None else None
    try:
        body = path_body_from_args(args, scene)
    except (ValueError, OSError) as e:
        _err(f"path: {e}")
        return EXIT_USAGE
    path = c.create_path_from_body(args.id, body)
    n = int(path["frames"])
    os.makedirs(args.out_dir, exist_ok=True)
    bar = ProgressBar(enabled=not args.quiet)
    done = 0
    hits = 0

    def on_frame(i: int, f: Frame) -> None:
        nonlocal done, hits
        f.save(os.path.join(args.out_dir, frame_filename(i, n, args.format)))
        done += 1
        hits += f.cache == "hit"
        bar.update(done / n, f"{done}/{n} frames")

    try:
        c.path_frames(args.id, path["id"], range(n), max_workers=args.jobs, on_frame=on_frame,
                      layer=args.layer, format=args.format, **settings_from_args(args))
    finally:
        bar.finish()
    print(f"path {path['id']}: wrote {n} frames to {args.out_dir} ({hits} with cached maps)", file=sys.stderr)
    return EXIT_OK


def summarize_scene(s: dict) -> str:
    """A few lines for a person; ``status --json`` has everything."""
    lines = [f"id        {s.get('id')}"]
    status = s.get("status", "?")
    if status == "building":
        status += f" {float(s.get('progress') or 0) * 100:.0f}%"
        if s.get("phase"):
            status += f" ({s['phase']})"
    if status == "failed" and s.get("error"):
        status += f": {s['error'].get('code')}: {s['error'].get('message')}"
    lines.append(f"status    {status}")
    lines.append(f"scene     {s.get('triangles', '?')} triangles, {len(s.get('lights') or [])} lights, "
                 f"{s.get('cameras', '?')} cameras")
    ph = s.get("photons") or {}
    if ph:
        lines.append(f"photons   global {ph.get('global_emitted', 0)} emitted / {ph.get('global_stored', 0)} stored, "
                     f"caustic {ph.get('caustic_emitted', 0)} / {ph.get('caustic_stored', 0)}")
    fx = s.get("effects") or {}
    decisions = {k: v for k, v in fx.items() if isinstance(v, dict) and "enabled" in v}
    if decisions:
        lines.append("effects   " + ", ".join(f"{k} {'yes' if v['enabled'] else 'no'}" for k, v in decisions.items()))
    if s.get("timings"):
        lines.append("timings   " + ", ".join(f"{k} {float(v):.2f} s" for k, v in s["timings"].items()))
    b = s.get("bytes") or {}
    if b:
        lines.append(f"bytes     {b.get('total', 0)} ({'maps cached' if s.get('cached') else 'maps not in memory'})")
    for w in s.get("warnings") or []:
        lines.append(f"warning   {w}")
    return "\n".join(lines)


def cmd_status(c: Client, args) -> int:
    s = c.scene(args.id)
    print(json.dumps(s, indent=2) if args.json else summarize_scene(s))
    return EXIT_OK


def cmd_delete(c: Client, args) -> int:
    c.delete_scene(args.id)
    print(f"deleted {args.id}", file=sys.stderr)
    return EXIT_OK


def cmd_scenes(c: Client, args) -> int:
    scenes = c.scenes()
    if args.json:
        print(json.dumps(scenes, indent=2))
    else:
        width = max([len(s.get("name") or "-") for s in scenes] + [4])
        for s in scenes:
            print(f"{s.get('id')}  {(s.get('name') or '-'):<{width}}  {s.get('status')}  "
                  f"{s.get('triangles', '?')} triangles")
    return EXIT_OK


def cmd_health(c: Client, args) -> int:
    print(json.dumps(c.health()))
    return EXIT_OK


COMMANDS = {"upload": cmd_upload, "render": cmd_render, "path": cmd_path, "status": cmd_status,
            "delete": cmd_delete, "scenes": cmd_scenes, "health": cmd_health}


def read_token(token_file: str | None) -> str | None:
    """The bearer token: the first line of --token-file, else $PHOTONMAP_TOKEN, else none."""
    if token_file is None:
        return os.environ.get("PHOTONMAP_TOKEN") or None
    with open(token_file, encoding="utf-8") as f:
        token = f.readline().strip()
    if not token:
        raise ValueError(f"--token-file {token_file}: the first line is empty")
    return token


def main(argv: Sequence[str] | None = None) -> int:
    args = parse_args(argv)
    try:
        client = Client(args.server, timeout=args.timeout, token=read_token(args.token_file))
    except (OSError, ValueError) as e:
        _err(f"{args.command}: {e}")
        return EXIT_USAGE
    try:
        return COMMANDS[args.command](client, args)
    except ApiError as e:
        _err(f"{args.command}: {e.code}: {e.message} (HTTP {e.status})")
        return EXIT_API
    except ServerUnreachable as e:
        _err(f"cannot reach {args.server}: {e}")
        return EXIT_UNREACHABLE
    except PackError as e:
        _err(f"{args.command}: {e}")
        return EXIT_USAGE
    except (BuildFailed, BuildTimeout) as e:
        _err(str(e))
        return EXIT_BUILD
    except PhotonmapError as e:
        _err(str(e))
        return EXIT_API
    except OSError as e:
        _err(f"{args.command}: {e}")
        return EXIT_USAGE
    except KeyboardInterrupt:
        return 130

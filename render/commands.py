"""Command entry points of the render package, for vehicle/cli.py to wire.

Each takes an argparse Namespace and returns an exit code; ``add_*_arguments(parser)`` add
their options to a sub-parser:

    vehicle render SOURCE -o out.mp4 [--camera chase] [--width 640 --height 480 --fps 30]
                   [--no-hud] [--panel] [--channels roll,ay,travel] [--shadows]
                   [--stills N | --stills-at T,T,...]
                   [--ghost planar|ride|auto|FILE.csv] [--cones FILE.csv]
                   [--cone X,Y ...] [--t-start S --t-end S] [--antialias] [--label TEXT]
    vehicle compare SOURCE_A SOURCE_B -o out.mp4 [--labels A,B] [--camera front] ...
    vehicle view SOURCE [--speed 1.0] [--cones FILE.csv]

SOURCE is a result folder (with result.npz) or a scenario (name or TOML file), which is then
run first. CSV files have a header; cones need columns x, y; a ghost time, x, y, yaw (and
optionally z, pitch, roll, travel_fl ... travel_rr). ``--channels`` chooses what the HUD and
the panel show (default: the manoeuvre's; vehicle.render.overlay); ``--stills N`` writes N
PNG frames beside the video, evenly spread; ``--stills-at T,T`` the frames nearest those
times.
"""
from __future__ import annotations

import os
import sys
import time
from pathlib import Path


def load_source(source: str):
    """A Result from a result folder, or by running a scenario (name or file)."""
    from vehicle.results import Result

    src = Path(source)
    if (src / "result.npz").exists():
        return Result.load(src)
    if src.is_dir():
        raise ValueError(f"{source}: a folder without result.npz (a result folder is what "
                         "`vehicle run SCENARIO --out DIR` writes)")
    from vehicle.scenario import load_scenario

    sc = load_scenario(source)
    print(f"running scenario {source} ...", file=sys.stderr)
    return sc.run()


def _csv(path: str, columns: tuple[str, ...], optional: bool = False) -> dict:
    """The ``columns`` of a CSV file with a header (and, with ``optional``, all others)."""
    import numpy as np

    from vehicle.results import Result

    try:
        data = Result.read_csv(path)
    except (OSError, ValueError) as exc:
        raise ValueError(f"{path}: cannot be read as a CSV file with a header row ({exc})"
                         ) from None
    missing = [c for c in columns if c not in data]
    if missing:
        raise ValueError(f"{path}: needs the columns {', '.join(columns)} (missing "
                         f"{', '.join(missing)}; found {', '.join(data)})")
    keep = list(data) if optional else columns
    return {c: np.asarray(data[c], float) for c in keep}


def cones_from_args(args, result=None) -> list[tuple[float, float]]:
    """Cones from --cones/--cone, else those the run's scenario placed (ISO 3888 courses
    store theirs in the result's metadata)."""
    cones = []
    if getattr(args, "cones", None):
        d = _csv(args.cones, ("x", "y"))
        cones += list(zip(d["x"].tolist(), d["y"].tolist()))
    for spec in getattr(args, "cone", None) or []:
        try:
            x, y = (float(v) for v in spec.split(","))
        except ValueError:
            raise ValueError(f"--cone {spec!r}: expected X,Y in metres") from None
        cones.append((x, y))
    if not cones and result is not None and result.meta.get("cones"):
        cones = [tuple(c) for c in result.meta["cones"]]
    return cones


def add_common_arguments(p, camera: str, width: int, height: int) -> None:
    from vehicle.render.cameras import CAMERAS

    p.add_argument("-o", "--output", required=True,
                   help="video file (.mp4, .mkv, .mov, .avi: H.264; or .gif)")
    p.add_argument("--camera", default=camera, choices=CAMERAS, help="camera of the 3-D view")
    p.add_argument("--width", type=int, default=width, help="3-D view width [px]")
    p.add_argument("--height", type=int, default=height, help="3-D view height [px]")
    p.add_argument("--fps", type=int, default=30, help="frames per second of the video")
    p.add_argument("--no-hud", dest="hud", action="store_false", help="no text overlay")
    p.add_argument("--t-start", type=float, default=None, help="first frame time [s]")
    p.add_argument("--t-end", type=float, default=None, help="last frame time [s]")
    p.add_argument("--cones", default=None, help="CSV file of cone positions (x, y) [m]")
    p.add_argument("--cone", action="append", default=[], metavar="X,Y",
                   help="one cone at X,Y [m] (repeatable)")
    p.add_argument("--antialias", action="store_true",
                   help="4x multisampling (about 3.5x slower on a CPU renderer)")
    p.add_argument("--channels", default=None, metavar="A,B,...",
                   help="channels of the HUD and the panel (result channels, or the groups "
                        "travel, fz, steer_wheels, or seat_aw); default: the manoeuvre's")
    p.add_argument("--stills", type=int, default=0, metavar="N",
                   help="also write N frames, evenly spread, as PNG files beside the video")
    p.add_argument("--stills-at", default=None, metavar="T,T,...",
                   help="also write the frames nearest these times [s] as PNG files beside "
                        "the video (e.g. the moments of peak roll, for a report)")
    p.add_argument("--shadows", action="store_true",
                   help="real shadows of the car (about 2.5x slower on a CPU renderer)")


def add_render_arguments(p) -> None:
    """Options of ``vehicle render``."""
    p.add_argument("source", help="result folder or scenario")
    add_common_arguments(p, "chase", 640, 480)
    p.add_argument("--panel", "--plots", dest="panel", action="store_true",
                   help="channel plots beside the view")
    p.add_argument("--ghost", default=None,
                   help="an analytic model drawn as a translucent, outlined car: 'planar' "
                        "(the run's steer and speed; flat roads), 'ride' (the 7-DOF ride "
                        "model over the run's road; straight runs), 'auto' (whichever "
                        "applies), or a CSV with time, x, y, yaw")
    p.add_argument("--label", default=None, help="text in the top-right corner")


def add_compare_arguments(p) -> None:
    """Options of ``vehicle compare`` (side-by-side video of two results)."""
    p.add_argument("source_a", help="first result folder or scenario (left)")
    p.add_argument("source_b", help="second result folder or scenario (right)")
    add_common_arguments(p, "front", 480, 360)
    p.add_argument("--labels", default=None, help="two labels, comma-separated")
    p.add_argument("--no-panel", dest="panel", action="store_false",
                   help="no channel plots under the views")


def add_view_arguments(p) -> None:
    p.add_argument("source", help="result folder or scenario")
    p.add_argument("--speed", type=float, default=1.0, help="playback rate (1 = real time)")
    p.add_argument("--cones", default=None, help="CSV file of cone positions (x, y) [m]")
    p.add_argument("--cone", action="append", default=[], metavar="X,Y",
                   help="one cone at X,Y [m] (repeatable)")


def _report(info: dict) -> None:
    print(f"{info['frames']} frames at {info['width']}x{info['height']}, {info['fps']} fps, "
          f"{info['render_fps']:.1f} frames/s end to end ({info['draw_ms_per_frame']:.1f} ms "
          f"drawing a frame) -> {info['path']}")


def _errors_to_exit(name):
    """Report a ValueError/RenderError as ``vehicle NAME: error: ...`` and exit code 2."""
    def wrap(fn):
        def run(args) -> int:
            from vehicle.render.video import RenderError

            try:
                _check_sizes(args)
                return fn(args)
            except (ValueError, RenderError) as exc:
                print(f"vehicle {name}: error: {exc}", file=sys.stderr)
                return 2
        run.__name__, run.__doc__ = fn.__name__, fn.__doc__
        return run
    return wrap


def _check_sizes(args) -> None:
    for k in ("width", "height", "fps"):
        v = getattr(args, k, None)
        if v is not None and v <= 0:
            raise ValueError(f"--{k} {v}: must be > 0")
    if getattr(args, "stills", 0) < 0:
        raise ValueError(f"--stills {args.stills}: must be >= 0")
    if getattr(args, "stills_at", None) is not None:
        if getattr(args, "stills", 0):
            raise ValueError("--stills and --stills-at: give one of them")
        try:
            args.stills = [float(x) for x in args.stills_at.split(",") if x.strip()]
        except ValueError:
            raise ValueError(f"--stills-at {args.stills_at!r}: comma-separated times in "
                             "seconds, e.g. 2.2,2.6") from None
        if not args.stills:
            raise ValueError(f"--stills-at {args.stills_at!r}: no time given")
    out = str(getattr(args, "output", "") or "")
    if out:
        from vehicle.render.video import check_output

        check_output(out)
    if not out.lower().endswith(".gif"):
        for k in ("width", "height"):
            v = getattr(args, k, None)
            if v is not None and v % 2:
                raise ValueError(f"--{k} {v}: H.264 needs even sizes")


@_errors_to_exit("render")
def render(args) -> int:
    """``vehicle render``: one result to a video."""
    from vehicle.render.ghost import MODELS, ghost_arrays, model_ghost
    from vehicle.render.video import render as render_video

    result = load_source(args.source)
    ghost, ghost_label = None, "ghost"
    if getattr(args, "ghost", None):
        if args.ghost in MODELS:
            ghost, ghost_label = model_ghost(result, args.ghost)
        elif not Path(args.ghost).is_file():
            raise ValueError(f"--ghost {args.ghost!r}: one of {', '.join(MODELS)}, or a CSV "
                             "file with columns time, x, y, yaw (no such file)")
        else:
            ghost = ghost_arrays(_csv(args.ghost, ("time", "x", "y", "yaw"), optional=True))
            ghost_label = Path(args.ghost).stem
    info = render_video(result, args.output, camera=args.camera, width=args.width,
                        height=args.height, fps=args.fps, hud=getattr(args, "hud", True),
                        ghost=ghost, cones=cones_from_args(args, result),
                        panel=getattr(args, "panel", False), t_start=args.t_start,
                        t_end=args.t_end, antialias=getattr(args, "antialias", False),
                        label=getattr(args, "label", None), ghost_label=ghost_label,
                        channels=_channels(args, result), stills=getattr(args, "stills", 0),
                        shadows=getattr(args, "shadows", False))
    _report(info)
    return 0


def _channels(args, result):
    from vehicle.render.overlay import parse_channels

    text = getattr(args, "channels", None)
    return parse_channels(text, result.channels) if text else None


@_errors_to_exit("compare")
def compare(args) -> int:
    """``vehicle compare``: two results side by side."""
    from vehicle.render.video import render_side_by_side

    a, b = load_source(args.source_a), load_source(args.source_b)
    labels = (args.labels.split(",", 1) if args.labels else
              [Path(args.source_a).name, Path(args.source_b).name])
    info = render_side_by_side(a, b, args.output, labels=tuple(labels), camera=args.camera,
                               width=args.width, height=args.height, fps=args.fps,
                               hud=args.hud, panel=args.panel, t_start=args.t_start,
                               t_end=args.t_end, cones=cones_from_args(args, a),
                               antialias=args.antialias, channels=_channels(args, a),
                               stills=getattr(args, "stills", 0),
                               shadows=getattr(args, "shadows", False))
    _report(info)
    return 0


def has_display() -> bool:
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def view(args) -> int:
    """``vehicle view``: replay a result (or a scenario, run first) in MuJoCo's interactive
    viewer, looping. Without a display it says so and returns 2, before importing the
    viewer."""
    if not has_display():
        print("vehicle view: no display here (neither DISPLAY nor WAYLAND_DISPLAY is set), so "
              "MuJoCo's interactive viewer cannot open. Render a video instead:\n"
              f"    vehicle render {args.source} -o out.mp4 --camera chase", file=sys.stderr)
        return 2
    result = load_source(args.source)
    import mujoco
    import mujoco.viewer

    from vehicle.render.scene import build_render_model
    from vehicle.render.video import _Replay

    rm = build_render_model(result, cones=cones_from_args(args, result))
    data = mujoco.MjData(rm.model)
    replay = _Replay(result, rm.model)
    t0, t1 = float(replay.t[0]), float(replay.t[-1])
    span = max(t1 - t0, 1e-6)
    speed = float(getattr(args, "speed", 1.0) or 1.0)
    with mujoco.viewer.launch_passive(rm.model, data) as v:
        start = time.perf_counter()
        while v.is_running():
            t = t0 + ((time.perf_counter() - start) * speed) % span
            data.qpos[:] = replay.qpos(t)
            data.time = t
            mujoco.mj_forward(rm.model, data)
            v.sync()
            time.sleep(1 / 60)
    return 0

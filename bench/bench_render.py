"""Offscreen video speed: frames/s drawn (render only) and end to end (render + H.264 encode),
measured in the same run so that their ratio holds even on a shared machine.

    .venv/bin/python bench/bench_render.py [--result DIR] [--frames 90] [--size 640x480]
                                           [--repeat 3] [--fine] [--antialias] [--shadows]

Without --result the scenario hump_split_20kmh is run first (about 3 s). Cases (the chase
camera over the split hump: the car's body, wheels, road paint, shadows and HUD in view):

* render: the 3-D view with HUD (vehicle.render.video.View.draw), no encoder -- the
  reference the ratios are to;
* render, bare: the same model drawn without any of the drawn car, road paint or shadows
  (the builder's visual variant as it comes), no HUD: what the drawn detail costs;
* render+encode: vehicle.render.video.render() to an mp4 (ffmpeg runs in parallel, in its
  own process, fed through a pipe) -- the figure held against the floor of 25 frames/s;
* encode only: pre-drawn frames streamed to the encoder;
* panel + ghost: the view with the plot panel and the ride model's ghost, end to end;
* --shadows: real shadows (a shadow map), render only;
* --antialias: 4x multisampling (MuJoCo's default), render only;
* --fine: the fine (2 cm) road heightfield drawn instead of the coarse copy, render only.

Each case runs ``--repeat`` times, interleaved, and the best wall-clock rate is kept (other
processes on the same cores only ever slow a case down). CPU columns are the CPU time per
frame of this process (all its threads, llvmpipe's included) and of ffmpeg (children), which
depend much less on the machine's load than wall time. The load average is printed, and
the end-to-end rate is also given as the machine would run it alone: frames/s from the CPU
time per frame of both processes (renderer and encoder), on one core and on two.
"""
from __future__ import annotations

import argparse
import os
import resource
import sys
import tempfile
import time
from pathlib import Path

import numpy as np


def _result(path):
    from vehicle.results import Result

    if path:
        return Result.load(path)
    from vehicle.scenario import load_scenario

    return load_scenario("hump_split_20kmh").run()


class Clock:
    def __enter__(self):
        self.w0, self.c0 = time.perf_counter(), time.process_time()
        ru = resource.getrusage(resource.RUSAGE_CHILDREN)
        self.k0 = ru.ru_utime + ru.ru_stime
        return self

    def __exit__(self, *exc):
        self.wall = time.perf_counter() - self.w0
        self.cpu = time.process_time() - self.c0
        ru = resource.getrusage(resource.RUSAGE_CHILDREN)
        self.child = ru.ru_utime + ru.ru_stime - self.k0


def _bare(view) -> None:
    """Hide what render/ adds to the builder's visual car and road (group 2 -> 3)."""
    import mujoco

    m = view.model
    added = set(view.rm.body_geoms.tolist()) | {g for gs in view.rm.wheel_geoms.values()
                                                for g in gs.tolist()}
    for g in range(m.ngeom):
        name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) or ""
        if g in added or name.startswith("render_") or m.geom_group[g] == 5:
            m.geom_group[g] = 3


def case_draw(result, times, w, h, fine=False, bare=False, **kw):
    import mujoco

    from vehicle.render.video import View

    v = View(result, "chase", w, h, 30, times=times, **kw)
    if bare:
        _bare(v)
    if fine:   # show the fine heightfield (group 4 -> 2), hide the coarse copy
        m = v.model
        for g in range(m.ngeom):
            if m.geom_type[g] == mujoco.mjtGeom.mjGEOM_HFIELD:
                m.geom_group[g] = 2 if m.geom_group[g] == 4 else 4
    buf = np.empty((h, w, 3), np.uint8)
    try:
        v.draw(float(times[0]), buf)           # warm-up: shaders, textures
        with Clock() as c:
            for t in times:
                v.draw(float(t), buf)
        return c
    finally:
        v.close()


def case_encode(frames, n, w, h, out):
    from vehicle.render.video import VideoSink

    with Clock() as c:
        sink = VideoSink(out, (h, w), 30)
        for k in range(n):
            sink.add(frames[k % len(frames)])
        sink.close()
    return c


def case_render(result, times, w, h, out, **kw):
    from vehicle.render.video import render

    with Clock() as c:
        info = render(result, out, width=w, height=h, fps=30, t_start=float(times[0]),
                      t_end=float(times[-1]), **kw)
    # render() includes building the model (~1 s); count its frames' share only
    c.info = info
    return c


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--result", default=None, help="a saved result folder")
    ap.add_argument("--frames", type=int, default=90)
    ap.add_argument("--size", default="640x480")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--fine", action="store_true")
    ap.add_argument("--antialias", action="store_true")
    ap.add_argument("--shadows", action="store_true")
    args = ap.parse_args(argv)
    w, h = (int(v) for v in args.size.split("x"))
    from vehicle.render.ghost import model_ghost
    from vehicle.render.video import View, frame_times

    result = _result(args.result)
    t_state = result.states["time"]
    times = frame_times(float(t_state[0]), float(t_state[-1]), 30)[:args.frames]
    n = len(times)
    print(f"{n} frames at {w}x{h}, best of {args.repeat}; load average before: "
          f"{', '.join(f'{x:.2f}' for x in os.getloadavg())}; {os.cpu_count()} CPUs")
    ghost, ghost_label = model_ghost(result, "auto")
    v = View(result, "chase", w, h, 30, times=times)
    frames = [v.draw(float(t)).copy() for t in times[:30]]
    v.close()
    best: dict[str, tuple] = {}

    def keep(name, c, frames_=n, wall=None):
        wall = c.wall if wall is None else wall
        row = (frames_ / wall, 1e3 * c.cpu / frames_, 1e3 * c.child / frames_)
        if name not in best or row[0] > best[name][0]:
            best[name] = row

    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(args.repeat):
            keep("render (3-D view + HUD)", case_draw(result, times, w, h))
            keep("render, no HUD", case_draw(result, times, w, h, hud=False))
            keep("render, bare (no drawn car, road paint, shadows, HUD)",
                 case_draw(result, times, w, h, bare=True, hud=False, note=False))
            keep("encode only (pre-drawn frames)",
                 case_encode(frames, n, w, h, Path(tmp) / "e.mp4"))
            c = case_render(result, times, w, h, Path(tmp) / "a.mp4")
            keep("render+encode (render(), model build excluded)", c,
                 wall=n / c.info["render_fps"])
            c = case_render(result, times, w, h, Path(tmp) / "b.mp4", ghost=ghost, panel=True,
                            ghost_label=ghost_label)
            keep(f"render+encode, panel + ghost ({c.info['width']}x{h})", c,
                 wall=n / c.info["render_fps"])
            if args.shadows:
                keep("render, real shadows", case_draw(result, times, w, h, shadows=True))
            if args.antialias:
                keep("render, 4x multisampling", case_draw(result, times, w, h,
                                                           antialias=True))
            if args.fine:
                keep("render, fine heightfield drawn",
                     case_draw(result, times[:15], w, h, fine=True), frames_=15)
    ref = best["render (3-D view + HUD)"][0]
    print(f"{'case':52s} {'frames/s':>8s} {'ratio':>6s} {'CPU ms/f':>9s} {'ffmpeg ms/f':>11s}")
    for name, (fps, cpu, child) in best.items():
        print(f"{name:52s} {fps:8.1f} {fps / ref:6.2f} {cpu:9.1f} {child:11.1f}")
    print("(CPU of render() cases includes the model build; x264 preset ultrafast, crf 23)")
    fps = best["render+encode (render(), model build excluded)"][0]
    _, draw_cpu, _ = best["render (3-D view + HUD)"]
    _, pipe_cpu, enc_cpu = best["encode only (pre-drawn frames)"]
    per_frame = draw_cpu + pipe_cpu + enc_cpu
    floor = 25.0
    alone1, alone2 = 1e3 / per_frame, 2e3 / per_frame
    print(f"end to end at {w}x{h}: {fps:.1f} frames/s on this machine as loaded (floor "
          f"{floor:g}: {'met' if fps >= floor else 'not met'}); alone, from the CPU time per "
          f"frame (draw {draw_cpu:.1f} + pipe {pipe_cpu:.1f} + x264 {enc_cpu:.1f} ms): "
          f"{alone1:.1f} frames/s on one core, up to {alone2:.1f} on two (floor "
          f"{'met' if alone1 >= floor else 'not met'} on one core)")
    print(f"load average after: {', '.join(f'{x:.2f}' for x in os.getloadavg())}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

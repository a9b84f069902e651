"""Offscreen videos (vehicle.render): every video made here is decoded (imageio-ffmpeg's
reader; mediapy.read_video does not work with this ffmpeg build) and checked for frame
count, size and rate, blank frames, where the car is, the ghost, and determinism.

One 2 s lane-change result (the seed scenario, truncated), saved and loaded back, serves all
tests; videos are 160x120 or 320x240 and at most 2 s long.
"""
from __future__ import annotations

import argparse
import math
import sys

import numpy as np
import pytest

from vehicle.render.cameras import project
from vehicle.render.video import RenderError, View, frame_times, iter_frames, render

W, H = 320, 240


@pytest.fixture(scope="module")
def result(tmp_path_factory):
    from vehicle.results import Result
    from vehicle.scenario import load_scenario

    sc = load_scenario("lane_change_seed_80kmh")
    sc.duration = 2.0
    d = tmp_path_factory.mktemp("lane_change")
    sc.run().save(d)
    return Result.load(d)


def decode(path):
    import imageio_ffmpeg

    gen = imageio_ffmpeg.read_frames(str(path))
    meta = next(gen)
    w, h = meta["size"]
    frames = np.stack([np.frombuffer(f, np.uint8).reshape(h, w, 3).copy() for f in gen])
    gen.close()
    return meta, frames


def body_mask(frame):
    """Pixels of the car's blue paint (render.carbody.PAINT): blue dominant with its chroma
    (the sky, the grey road, white lines, red humps and the magenta ghost are all far from
    it)."""
    f = frame.astype(float)
    r, g, b = f[..., 0], f[..., 1], f[..., 2]
    return (b > 70) & (b > 2.2 * r) & (b > 1.35 * g)


def centroid(mask):
    rows, cols = np.nonzero(mask)
    return np.array([cols.mean(), rows.mean()]) if rows.size else np.array([np.nan, np.nan])


def box_centre(mask):
    """Centre of the bounding box of a mask's pixels (column, row)."""
    rows, cols = np.nonzero(mask)
    return np.array([0.5 * (cols.min() + cols.max()), 0.5 * (rows.min() + rows.max())])


def assert_not_blank(frames, threshold=8.0):
    std = frames.reshape(len(frames), -1).std(axis=1)
    assert std.min() > threshold, f"blank frames: per-frame pixel std {std.min():.1f}"


def at(result, name, times):
    return np.interp(times, result["time"], result[name])


# ---- format ------------------------------------------------------------------------------
def test_mp4_frame_count_size_rate_and_no_blank_frames(result, tmp_path):
    out = tmp_path / "chase.mp4"
    info = render(result, out, camera="chase", width=160, height=120, fps=20, t_start=0.5,
                  t_end=1.5)
    meta, frames = decode(out)
    assert meta["size"] == (160, 120) and meta["fps"] == pytest.approx(20.0)
    assert len(frames) == info["frames"] == 21        # 0.5, 0.55, ..., 1.5 s
    assert meta["codec"].startswith("h264")
    assert_not_blank(frames)


def test_gif(result, tmp_path):
    out = tmp_path / "top.gif"
    info = render(result, out, camera="top", width=160, height=120, fps=10, t_end=0.5)
    meta, frames = decode(out)
    assert meta["size"] == (160, 120) and len(frames) == info["frames"] == 6
    assert_not_blank(frames)


def test_frame_times_and_errors(result, tmp_path):
    assert len(frame_times(0.0, 2.0, 30)) == 61
    assert frame_times(0.0, 2.0, 30, t_start=0.5, t_end=1.0)[[0, -1]] == pytest.approx(
        [0.5, 1.0])
    with pytest.raises(ValueError, match="camera"):
        render(result, tmp_path / "x.mp4", camera="drone")
    with pytest.raises(ValueError, match="even"):
        render(result, tmp_path / "x.mp4", width=161, height=120, t_end=0.1)
    from vehicle.results import Result

    bare = Result(channels=result.channels, meta=result.meta, states={})
    with pytest.raises(RenderError, match="no stored states"):
        render(bare, tmp_path / "x.mp4")


# ---- where the car is --------------------------------------------------------------------
def test_chase_view_keeps_the_car_centred(result, tmp_path):
    """Through the lane change (yaw up to ~4 deg, 2.3 m sideways) the body stays centred."""
    out = tmp_path / "chase.mp4"
    render(result, out, camera="chase", width=W, height=H, fps=15, hud=False)
    meta, frames = decode(out)
    assert len(frames) == 31
    assert_not_blank(frames)
    for k, f in enumerate(frames):
        m = body_mask(f)
        assert m.sum() > 0.02 * W * H, f"frame {k}: car not found ({m.sum()} px)"
        cx, cy = centroid(m)
        assert abs(cx - W / 2) < 0.06 * W, f"frame {k}: car at column {cx:.0f} of {W}"
        assert abs(cy - H / 2) < 0.2 * H, f"frame {k}: car at row {cy:.0f} of {H}"


def test_side_view_follows_the_trajectory(result, tmp_path):
    """Fixed trackside camera: the car crosses the picture left to right, monotonic in x,
    and its pixel displacement is the projection of its world displacement (pinhole model
    with MuJoCo's free-camera geometry) within 3 px + 3 %."""
    out = tmp_path / "side.mp4"
    info = render(result, out, camera="trackside", width=W, height=H, fps=10, hud=False,
                  t_start=0.5, t_end=2.0)
    meta, frames = decode(out)
    times = frame_times(0.0, 2.0, 10, 0.5, 2.0)
    assert len(frames) == len(times) == 16 and meta["size"] == (W, H)
    assert_not_blank(frames)
    cx = np.array([centroid(body_mask(f))[0] for f in frames])
    assert np.all(np.isfinite(cx))
    assert np.all(np.diff(cx) > 0), f"not monotonic: {np.round(cx, 1)}"
    world = np.column_stack([at(result, n, times) for n in ("x", "y", "z")])
    px = project(world, info["camera"], W, H, info["camera"]["fovy"])[:, 0]
    measured, expected = cx - cx[0], px - px[0]
    assert expected[-1] > 0.5 * W        # the car crosses most of the picture
    err = np.abs(measured - expected)
    assert np.all(err <= 3.0 + 0.03 * np.abs(expected)), \
        f"pixel displacement off by up to {err.max():.1f} px"


def test_ghost_drawn_where_its_trajectory_says(result, tmp_path):
    """A ghost offset 3 m to the left of the car: in the top view its shell is found (a
    segmentation pass) at the projected offset within 2 px, and in the decoded video the
    pixels there are orange. Cones are drawn where asked."""
    dy = 3.0
    ghost = {"time": result["time"], "x": result["x"], "y": result["y"] + dy,
             "yaw": result["yaw"]}
    times = frame_times(0.0, 2.0, 5, 0.6, 1.6)
    x_cone = float(at(result, "x", [1.0])[0]) + 4.0
    cones = [(x_cone, -2.5)]
    v = View(result, "top", W, H, 5, times=times, ghost=ghost, cones=cones, hud=False)
    try:
        car, gh = v.rm.body_geoms, v.rm.ghost_body_geoms
        expected_ghost_px = []
        for t in times:
            seg = v.segmentation(float(t))
            c_car = box_centre(np.isin(seg, car))     # the body, and the ghost body's outline:
            c_gh = box_centre(np.isin(seg, gh))       # rectangles about the same centre
            p = np.array([at(result, n, [t])[0] for n in ("x", "y", "z")])
            q = p + [0.0, dy, 0.0]
            cam = {k: getattr(v.rig.cam, k) for k in ("lookat", "distance", "azimuth",
                                                      "elevation")}
            pp = project([p, q], cam, W, H, v.rig.fovy)
            want = pp[1] - pp[0]
            assert want[1] < -30                       # left (+y) is up in the top view
            np.testing.assert_allclose(c_gh - c_car, want, atol=2.0)
            expected_ghost_px.append(c_car + want)
            if abs(t - 1.0) < 1e-9:
                cone_px = project([[x_cone, -2.5, 0.3]], cam, W, H, v.rig.fovy)[0]
                c_cone = centroid(np.isin(seg, v.rm.cone_geoms))
                np.testing.assert_allclose(c_cone, cone_px, atol=3.0)
    finally:
        v.close()
    out = tmp_path / "ghost.mp4"
    render(result, out, camera="top", width=W, height=H, fps=5, hud=False, ghost=ghost,
           t_start=0.6, t_end=1.6, ghost_label=None)
    _, frames = decode(out)
    assert len(frames) == len(times)
    for f, (c, r) in zip(frames, expected_ghost_px):
        patch = f[int(r) - 3:int(r) + 4, int(c) - 3:int(c) + 4].reshape(-1, 3).mean(axis=0)
        assert min(patch[0], patch[2]) > patch[1] + 30, \
            f"no magenta ghost at ({c:.0f}, {r:.0f}): {patch}"


def test_planar_ghost_tracks_the_mujoco_car(result):
    from vehicle.render.ghost import planar_ghost

    g = planar_ghost(result)
    assert g["time"][0] == pytest.approx(result["time"][0])
    assert g["time"][-1] == pytest.approx(result["time"][-1], abs=1e-6)
    y = np.interp(g["time"], result["time"], result["y"])
    assert np.max(np.abs(g["y"] - y)) < 0.3           # same manoeuvre, simpler model
    assert np.max(np.abs(g["y"])) > 1.0
    # the ghost rolls: the planar model's roll degree of freedom ("dynamic" configuration)
    # against the MuJoCo car's roll, within 15 % of its peak (~5 % measured on this 0.5 Hz
    # sine; a model without roll would be 100 % off), and drawn with that roll
    roll = np.interp(g["time"], result["time"], result["roll"])
    peak = np.max(np.abs(roll))
    assert peak > np.radians(0.5)
    assert np.max(np.abs(g["roll"] - roll)) < 0.15 * peak
    assert np.array_equal(g["roll"], g["channels"]["roll"])


# ---- determinism, side by side, commands -------------------------------------------------
def test_same_result_same_frames(result, tmp_path):
    kw = dict(camera="chase", width=160, height=120, fps=10, t_start=0.8, t_end=1.4)
    raw = [np.stack([f.copy() for _, f in iter_frames(result, **kw)]) for _ in range(2)]
    assert np.array_equal(raw[0], raw[1])
    a, b = tmp_path / "a.mp4", tmp_path / "b.mp4"
    render(result, a, panel=True, **kw)
    render(result, b, panel=True, **kw)
    fa, fb = decode(a)[1], decode(b)[1]
    assert fa.shape == fb.shape and np.array_equal(fa, fb)


def test_side_by_side_with_panel(result, tmp_path):
    from vehicle.render.video import render_side_by_side

    out = tmp_path / "sbs.mp4"
    info = render_side_by_side(result, result, out, labels=("left", "right"), camera="front",
                               width=160, height=120, fps=10, t_start=0.5, t_end=1.5,
                               panel_width=120)
    meta, frames = decode(out)
    assert meta["size"] == (2 * 160 + 120, 120) == (info["width"], info["height"])
    assert len(frames) == 11
    assert_not_blank(frames)
    # the same result on both sides: the two views agree away from their labels
    left, right = frames[:, 60:95, :160].astype(int), frames[:, 60:95, 160:320].astype(int)
    assert np.abs(left - right).mean() < 2.0
    # the panel's red time cursor moves right
    panel = frames[:, :, 320:].astype(int)
    red = (panel[..., 0] > panel[..., 1] + 90) & (panel[..., 0] > panel[..., 2] + 90)
    cols = [np.median(np.nonzero(m)[1]) for m in red]
    assert np.all(np.diff(cols) > 0), cols


def test_render_command(result, tmp_path):
    from vehicle.render import commands

    src = tmp_path / "res"
    result.save(src)
    ap = argparse.ArgumentParser()
    commands.add_render_arguments(ap)
    out = tmp_path / "cmd.mp4"
    args = ap.parse_args([str(src), "-o", str(out), "--width", "160", "--height", "120",
                          "--fps", "10", "--t-end", "0.5", "--panel", "--cone", "20,1.5",
                          "--camera", "wheel"])
    assert commands.render(args) == 0
    meta, frames = decode(out)
    assert len(frames) == 6 and meta["size"][1] == 120
    assert_not_blank(frames)


def test_view_says_clearly_when_there_is_no_display(monkeypatch, capsys):
    from vehicle.render import commands

    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    had_viewer = "mujoco.viewer" in sys.modules
    rc = commands.view(argparse.Namespace(source="lane_change_seed_80kmh", speed=1.0,
                                          cones=None, cone=[]))
    assert rc != 0
    err = capsys.readouterr().err
    assert "no display" in err and "vehicle render" in err
    assert ("mujoco.viewer" in sys.modules) == had_viewer


def test_projection_matches_mujoco_camera():
    """cameras.camera_frame is MuJoCo's free-camera geometry (mjv_updateScene)."""
    import mujoco

    from vehicle.render.cameras import camera_frame

    m = mujoco.MjModel.from_xml_string("<mujoco><worldbody><geom size='1'/></worldbody>"
                                       "</mujoco>")
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    cam.lookat[:] = [3, -2, 0.5]
    cam.distance, cam.azimuth, cam.elevation = 12.0, 37.0, -21.0
    scn = mujoco.MjvScene(m, 100)
    mujoco.mjv_updateScene(m, d, mujoco.MjvOption(), None, cam, mujoco.mjtCatBit.mjCAT_ALL,
                           scn)
    pos, f, u = camera_frame(cam.lookat, cam.distance, cam.azimuth, cam.elevation)
    gl = scn.camera[0]
    np.testing.assert_allclose(0.5 * (scn.camera[0].pos + scn.camera[1].pos), pos, atol=1e-6)
    np.testing.assert_allclose(gl.forward, f, atol=1e-6)
    np.testing.assert_allclose(gl.up, u, atol=1e-6)
    assert math.degrees(2 * math.atan(gl.frustum_top / gl.frustum_near)) == pytest.approx(
        m.vis.global_.fovy)


def test_view_replays_in_the_viewer_when_a_display_exists(result, tmp_path, monkeypatch):
    """With a display the stored states are replayed into mujoco.viewer.launch_passive
    (replaced here by a stand-in that closes after three frames)."""
    import mujoco.viewer

    from vehicle.render import commands

    src = tmp_path / "res"
    result.save(src)
    seen = []

    class FakeViewer:
        def __init__(self, model, data):
            self.model, self.data, self.n = model, data, 0

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            return False

        def is_running(self):
            return self.n < 3

        def sync(self):
            self.n += 1
            seen.append(self.data.qpos.copy())

    monkeypatch.setenv("DISPLAY", ":99")
    monkeypatch.setattr(mujoco.viewer, "launch_passive", FakeViewer)
    rc = commands.view(argparse.Namespace(source=str(src), speed=1.0, cones=None,
                                          cone=["10,2"]))
    assert rc == 0 and len(seen) == 3
    assert np.all(np.isfinite(seen)) and seen[0].shape == result.states["qpos"][0].shape

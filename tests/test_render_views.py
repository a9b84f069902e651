"""What the videos show (vehicle.render, issue 16): the wheels, the ghost, the HUD's numbers,
the overlays chosen by the manoeuvre, cameras that frame the car, stills, the user's body
mesh, and ghosts refused where their model does not apply.

Two results: the seed lane change (2 s, flat road, steering) and the split hump (3.6 s,
round-top 3.7 m x 75 mm under the left track, 20 km/h, straight). Frames are 320 x 240 and
the pixel figures below are for that size; segmentation passes (MuJoCo's, geom ids per
pixel) say which geom is where.
"""
from __future__ import annotations

import argparse
import math
import re

import numpy as np
import pytest

from tests.test_render_video import result  # noqa: F401  (the lane change, a fixture)
from vehicle.conventions import CORNERS
from vehicle.render.video import View, render

W, H = 320, 240
NPX = W * H


@pytest.fixture(scope="module")
def lane_change(result):
    """The 2 s seed lane change of tests/test_render_video.py (its fixture, imported)."""
    return result


@pytest.fixture(scope="module")
def hump(tmp_path_factory):
    from vehicle.results import Result
    from vehicle.scenario import load_scenario

    sc = load_scenario("hump_split_20kmh")
    sc.duration = 3.6            # the rear wheels leave the hump at 3.4 s
    d = tmp_path_factory.mktemp("hump")
    sc.run().save(d)
    return Result.load(d)


def _centroid(mask):
    rows, cols = np.nonzero(mask)
    return np.array([cols.mean(), rows.mean()])


# ---- the wheels ----------------------------------------------------------------------------
def _wheel_pixels(result, camera, times):
    """Per frame time: corner -> mask of that wheel's pixels (segmentation pass)."""
    v = View(result, camera, W, H, 10, times=times, hud=False, note=False)
    try:
        out = []
        for t in times:
            seg = v.segmentation(float(t))
            out.append({c: np.isin(seg, v.rm.wheel_geoms[c]) for c in CORNERS})
        return out
    finally:
        v.close()


@pytest.mark.parametrize("camera, near, share", [("chase", ("rl", "rr"), 0.0008),
                                                  ("side", ("rr", "fr"), 0.005)])
def test_wheels_visible_in_chase_and_side_views(lane_change, camera, near, share):
    """From behind, both rear tyres show below and beside the body (each at least 0.08 % of
    the picture, the left one on the image's left); from the right side, both right-hand
    wheels show whole (each at least 0.5 %, the rear one on the image's left) and the far
    side's are hidden. Measured: ~0.13-0.2 % and ~0.6-0.9 %. The old box body hid every
    wheel from behind."""
    for t, px in zip((0.5, 1.0, 1.5, 2.0), _wheel_pixels(lane_change, camera,
                                                         np.array([0.5, 1.0, 1.5, 2.0]))):
        for c in near:
            assert px[c].sum() >= share * NPX, f"{camera} t={t}: {c} {px[c].sum()} px"
        assert _centroid(px[near[0]])[0] < _centroid(px[near[1]])[0]
        if camera == "side":
            assert px["fl"].sum() + px["rl"].sum() < 0.1 * px["fr"].sum()


def test_front_and_rear_tell_apart(lane_change):
    """From behind, the yellow rear number plate and both tail lamps are in view and the
    head lamps and the white front plate are not; from ahead, the reverse (segmentation
    pixel counts, each shown part at least 0.05 % of the picture: 38 px; measured 47-252)."""
    import mujoco

    for camera, shown, hidden in (("chase", ("plate_rear", "tail_l", "tail_r"),
                                   ("plate_front", "head_l", "head_r")),
                                  ("front", ("plate_front", "head_l", "head_r"),
                                   ("plate_rear", "tail_l", "tail_r"))):
        v = View(lane_change, camera, W, H, 10, times=np.array([1.0]), hud=False, note=False)
        try:
            seg = v.segmentation(1.0)

            def px(part):
                g = mujoco.mj_name2id(v.model, mujoco.mjtObj.mjOBJ_GEOM, f"car_body_{part}")
                assert g >= 0, part
                return int((seg == g).sum())
            for part in shown:
                assert px(part) >= 0.0005 * NPX, f"{camera}: {part} {px(part)} px"
            for part in hidden:
                assert px(part) == 0, f"{camera}: {part} seen"
        finally:
            v.close()


def test_corner_camera_shows_the_hump_side_wheels(hump):
    """On the left-track split hump the corner camera stands on the left: the left wheels
    show whole (the near front one at least 1.5 % of the picture, the rear one 0.8 %;
    measured 2.1 % and 1.2 %), the right ones are mostly hidden behind the car;
    the front-left wheel's travel over the hump shows as its centre moving up the picture
    relative to the body."""
    from vehicle.render.cameras import hump_side
    from vehicle.render.scene import road_from_meta

    assert hump_side(road_from_meta(hump.meta)) == 1
    i = int(np.argmax(hump["travel_fl"]))
    times = np.array([1.2, float(hump["time"][i])])   # before the hump; FL wheel at its crest
    v = View(hump, "corner", W, H, 10, times=times, hud=False, note=False)
    try:
        rel = []
        for t in times:
            seg = v.segmentation(float(t))
            px = {c: np.isin(seg, v.rm.wheel_geoms[c]) for c in CORNERS}
            for c, share in (("fl", 0.015), ("rl", 0.008)):
                assert px[c].sum() >= share * NPX, f"t={t}: {c} {px[c].sum()} px"
            assert px["fr"].sum() < 0.25 * px["fl"].sum()
            body_top = np.nonzero(np.isin(seg, v.rm.body_geoms))[0].min()
            rel.append(_centroid(px["fl"])[1] - body_top)
        travel = np.interp(times, hump["time"], hump["travel_fl"])
        assert travel[1] > 0.015 > abs(travel[0])
        assert rel[1] < rel[0] - 1.0, f"wheel centre row below the roof: {rel}"
    finally:
        v.close()


def test_wheel_spin_is_unambiguous(lane_change):
    """One red spoke per wheel: its angle in the side view turns with the wheel's rotation
    (the spin rate times the time between two frames, less than half a turn), clockwise on
    the image for a car moving to the right. Frames chosen with the mark in the lower half
    of the wheel, below the arch that hides the upper half."""
    from vehicle.render.cameras import project

    v = View(lane_change, "side", W, H, 60, times=np.array([1.0]), hud=False, note=False)
    try:
        def joint_angle(t):          # the wheel's x axis in the image plane (x right, z up)
            v.pose(t)
            R = v.data.xmat[v.rm.wheels["fr"]].reshape(3, 3)
            return math.atan2(R[2, 0], R[0, 0])

        cand = np.arange(0.9, 1.1, 1 / 480)
        t0 = float(cand[np.argmin([abs(joint_angle(t) - math.radians(-55)) for t in cand])])
        t1 = t0 + 1.0 / 60
        angles = []
        for t in (t0, t1):
            img = v.draw(t).astype(int)
            seg = v.segmentation(t)
            wheel = np.isin(seg, v.rm.wheel_geoms["fr"])
            red = wheel & (img[..., 0] > 150) & (img[..., 1] < 90) & (img[..., 2] < 90)
            assert red.sum() > 3, f"no red mark on the front-right wheel at {t}"
            hub = v.data.xpos[v.rm.wheels["fr"]]
            cam = {k: getattr(v.rig.cam, k) for k in ("lookat", "distance", "azimuth",
                                                      "elevation")}
            c = project([hub], cam, W, H, v.rig.fovy)[0]
            m = _centroid(red)
            angles.append(math.atan2(-(m[1] - c[1]), m[0] - c[0]))
        omega = float(np.interp(t0, lane_change["time"], lane_change["omega_fr"]))
        turn = omega * (t1 - t0)                        # rad, positive: rolling forward
        assert 0.2 < turn < math.pi
        seen = (angles[0] - angles[1]) % (2 * math.pi)  # clockwise on the image
        assert seen == pytest.approx(turn, abs=0.12), (angles, turn)
        assert angles[0] == pytest.approx(math.radians(-55), abs=0.15)
    finally:
        v.close()


# ---- the ghost ---------------------------------------------------------------------------------
def test_ghost_and_car_separable_even_where_they_coincide(lane_change):
    """The ghost at the car's own pose (the worst case, e.g. at rest): in the segmentation
    pass at least 85 % of the car's body stays visible (the ghost's opaque parts are thin
    outlines, its fill translucent); in the picture every ghost pixel is magenta (no car,
    road or sky pixel is), and the car's pixels change by less than 30 levels on average
    (seen through the fill). Measured: 90-93 %, 100 %, ~15 levels."""
    ghost = {k: lane_change[k] for k in ("time", "x", "y", "yaw")}
    for cam in ("chase", "side", "top"):
        v0 = View(lane_change, cam, W, H, 10, times=np.array([1.0]), hud=False, note=False)
        try:
            seg0 = v0.segmentation(1.0)
            img0 = v0.draw(1.0).astype(int)
            body = v0.rm.body_geoms
        finally:
            v0.close()
        v = View(lane_change, cam, W, H, 10, times=np.array([1.0]), ghost=ghost, hud=False,
                 note=False)
        try:
            seg = v.segmentation(1.0)
            img = v.draw(1.0).astype(int)
            car0, car = np.isin(seg0, body), np.isin(seg, body)
            gh = np.isin(seg, v.rm.ghost_geoms)
            assert gh.sum() > 0.002 * NPX, f"{cam}: ghost outline not drawn"
            assert car.sum() >= 0.85 * car0.sum(), f"{cam}: {car.sum()} of {car0.sum()}"
            magenta = (np.minimum(img[..., 0], img[..., 2]) - img[..., 1]) > 50
            assert magenta[gh].mean() > 0.97, f"{cam}: ghost pixels not magenta"
            assert magenta[~gh].mean() < 0.005, f"{cam}: magenta outside the ghost"
            seen = car0 & car
            change = np.abs(img[seen] - img0[seen]).mean()
            assert change < 30, f"{cam}: the car's colours change by {change:.0f} levels"
        finally:
            v.close()


def test_ghost_models_refused_where_they_do_not_apply(lane_change, hump):
    from vehicle.render.ghost import GhostNotApplicable, applicability, model_ghost

    why = applicability(hump)
    assert why["ride"] is None and "road" in why["planar"] and "round_top" in why["planar"]
    why = applicability(lane_change)
    assert why["planar"] is None and "steers" in why["ride"]
    with pytest.raises(GhostNotApplicable, match=r"planar model has no road.*--ghost ride"):
        model_ghost(hump, "planar")
    with pytest.raises(GhostNotApplicable, match=r"ride model.*steers.*--ghost planar"):
        model_ghost(lane_change, "ride")
    assert model_ghost(hump, "auto")[1].startswith("ride")
    assert model_ghost(lane_change, "auto")[1].startswith("planar")
    with pytest.raises(ValueError, match="one of planar, ride, auto"):
        model_ghost(hump, "bicycle")


def test_ride_ghost_posed_by_the_ride_model(hump):
    """The ride ghost's body is drawn at the model's heave, pitch and roll: the mocap pose
    read back (ISO z-y-x angles) equals the ride model's output at the frame time; over the
    hump the model's roll follows MuJoCo's (both peak 2-3 deg, right side down, within 0.5
    deg of each other at the frame)."""
    from vehicle.render.ghost import model_ghost

    g, label = model_ghost(hump, "ride")
    t = 2.3
    v = View(hump, "side", W, H, 10, times=np.array([t]), ghost=g, hud=False)
    try:
        v.pose(t)
        q = v.data.mocap_quat[v.rm.ghost_mocap]
        w, x, y, z = q
        roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
        pitch = math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x))))
        assert roll == pytest.approx(np.interp(t, g["time"], g["roll"]), abs=1e-6)
        assert pitch == pytest.approx(np.interp(t, g["time"], g["pitch"]), abs=1e-6)
        zc = v.data.mocap_pos[v.rm.ghost_mocap][2]
        assert zc == pytest.approx(np.interp(t, g["time"], g["z"]), abs=1e-9)
        roll_mj = float(np.interp(t, hump["time"], hump["roll"]))
        assert math.radians(1.5) < roll_mj < math.radians(3.5)
        assert abs(roll - roll_mj) < math.radians(0.5)
        # the ghost's front-left wheel sits at the model's travel
        k = v.rm.ghost_wheel_mocaps["fl"]
        R = np.empty(9)
        import mujoco

        mujoco.mju_quat2Mat(R, q)
        local = R.reshape(3, 3).T @ (v.data.mocap_pos[k] - v.data.mocap_pos[v.rm.ghost_mocap])
        assert local[2] - v.rm.corner_pos["fl"][2] == pytest.approx(
            np.interp(t, g["time"], g["travel_fl"]), abs=1e-9)
    finally:
        v.close()


# ---- HUD and overlays ---------------------------------------------------------------------
def _numbers(line):
    return [float(s) for s in re.findall(r"[-+]?\d+\.\d+", line)]


@pytest.mark.parametrize("which", ["lane_change", "hump"])
def test_hud_numbers_are_the_channels_at_that_frame(which, request):
    """The HUD of a frame shows the channels at the frame's own time in display units
    (deg, mm, km/h, m/s^2), to the digits printed: the numbers parsed back from the drawn
    lines equal the channels interpolated at t; the pixels of the HUD are exactly that text
    drawn over the frame without HUD."""
    from vehicle.render.overlay import draw_text_box

    res = request.getfixturevalue(which)
    t = 1.37 if which == "lane_change" else 2.41
    v = View(res, "chase", W, H, 10, times=np.array([t]), note=False)
    try:
        with_hud = v.draw(t).copy()
        v.hud = False
        bare = v.draw(t).copy()
        vals = v.values(t)
        lines = v.hud_text(vals)
        draw_text_box(bare, lines, "tl", v.font_size)
        assert v.wheel_gauge == (which == "lane_change")
        if v.wheel_gauge:
            v._draw_wheel_gauge(bare, vals["steering_wheel_angle"], 0)
        assert np.array_equal(with_hud, bare)
    finally:
        v.close()
    at = lambda name: float(np.interp(t, res["time"], res[name]))
    got = {ln.split()[0] if not ln.startswith(" ") else "rear": ln for ln in lines}
    assert _numbers(lines[0])[:2] == pytest.approx([t, 3.6 * at("speed")], abs=0.051)
    if which == "lane_change":
        assert [ln.split("  ")[0].strip() for ln in lines[1:]] == [
            "road-wheel steer", "lateral acceleration", "yaw rate", "side-slip angle", "roll"]
        want = [math.degrees(at("steer")), at("ay"), math.degrees(at("yaw_rate")),
                math.degrees(at("side_slip")), math.degrees(at("roll"))]
        for line, w in zip(lines[1:], want):
            assert _numbers(line)[0] == pytest.approx(w, abs=0.0051), line
        assert "°/s" in lines[3] and "m/s²" in lines[2] and lines[2].endswith(
            f"({at('ay') / 9.80665:+5.2f} g)")
    else:
        assert got["heave"] and got["pitch"] and got["roll"]
        assert _numbers(got["heave"])[0] == pytest.approx(1e3 * at("heave"), abs=0.051)
        assert _numbers(got["pitch"])[0] == pytest.approx(math.degrees(at("pitch")), abs=0.0051)
        assert _numbers(got["roll"])[0] == pytest.approx(math.degrees(at("roll")), abs=0.0051)
        fl, fr = _numbers(got["travel"])
        rl, rr = _numbers(got["rear"])
        for c, n in zip(CORNERS, (fl, fr, rl, rr)):
            assert n == pytest.approx(1e3 * at(f"travel_{c}"), abs=0.051), c
        assert "seat a_w" in lines[-1] and _numbers(lines[-1])[0] > 0.05


def test_steering_wheel_gauge_turns_with_the_steering_wheel(lane_change):
    """Where the HUD shows steer, a steering-wheel gauge turns with the recorded
    steering-wheel angle: its red mark (the wheel's top) sits at pi/2 + angle from the
    image's +x axis, anticlockwise for a left turn (ISO 8855), to within 4 deg (measured
    from the mark's pixel centroid), and its caption prints the angle in degrees. A hump
    run (no steering) has no gauge."""
    from vehicle.render.overlay import WHEEL_MARK

    swa = lane_change["steering_wheel_angle"]
    t_all = lane_change["time"]
    picks = [float(t_all[np.argmax(swa)]), float(t_all[np.argmin(swa)]), 0.05]
    assert max(swa) > math.radians(15) and min(swa) < -math.radians(15)
    v = View(lane_change, "chase", W, H, 10, times=np.array(picks))
    try:
        for t in picks:
            img = v.draw(t)
            want = float(np.interp(t, t_all, swa))
            col, row, radius = v.wheel_gauge_centre(0)
            mark = np.all(img == np.array(WHEEL_MARK, np.uint8), axis=2)
            r0, c0 = int(row - 1.5 * radius), int(col - 1.5 * radius)
            rows, cols = np.nonzero(mark[r0:int(row + 1.5 * radius), c0:int(col + 1.5 * radius)])
            assert rows.size > 10, f"t={t}: no mark"
            phi = math.atan2(-(rows + r0 + 0.5 - row).mean(), (cols + c0 + 0.5 - col).mean())
            err = (phi - (math.pi / 2 + want) + math.pi) % (2 * math.pi) - math.pi
            assert abs(err) < math.radians(4), (t, math.degrees(phi), math.degrees(want))
            assert np.count_nonzero(mark) == rows.size          # no mark elsewhere
        assert f"steering wheel {math.degrees(want):+.2f}" in v._caption(want)
    finally:
        v.close()


def test_seat_aw_is_the_comfort_modules_running_rms(hump):
    """The HUD's seat a_w is vehicle.comfort's: the Wk-weighted vertical acceleration of the
    seat point, run through the 1 s running r.m.s.; its maximum is comfort.mtvv of the same
    weighted signal (the ISO 2631-1 MTVV)."""
    from vehicle import comfort
    from vehicle.render.overlay import seat_aw

    v = View(hump, "chase", 160, 120, 10, times=np.array([1.0]))
    try:
        t, aw = seat_aw(hump, v.model, v.rm.params, v.rm.chassis)
        st = hump.states
        fs = 1.0 / float(np.median(np.diff(st["time"])))
        q0 = 0   # the free joint is first in the car's state (vehicle.build)
        kin = comfort.point_kinematics(st["time"], st["qpos"][:, q0:q0 + 3],
                                       st["qpos"][:, q0 + 3:q0 + 7], st["qvel"][:, :3],
                                       st["qvel"][:, 3:6],
                                       comfort.SeatPoint().body_offset(v.rm.params))
        weighted = comfort.weight(kin["acc"][:, 2], fs, "Wk")
        assert float(aw.max()) == pytest.approx(comfort.mtvv(weighted, fs), rel=1e-9)
        assert 0.1 < aw.max() < 3.0
        assert aw[t < 1.5].max() < 0.05           # before the hump: smooth road
    finally:
        v.close()


def test_overlays_follow_the_manoeuvre_and_channels_option(lane_change, hump):
    from vehicle.render.overlay import manoeuvre, overlay_for, parse_channels

    assert manoeuvre(lane_change) == "lane_change" and manoeuvre(hump) == "hump"
    assert overlay_for(hump).hud == ("heave", "pitch", "roll", "travel", "seat_aw")
    assert overlay_for(lane_change).panel == ("steer", "ay", "yaw_rate", "side_slip", "roll")
    assert parse_channels("roll, travel,seat_aw", hump.channels) == ("roll", "travel",
                                                                     "seat_aw")
    with pytest.raises(ValueError, match=r"no channel 'rol' \(did you mean 'roll'\?\)"):
        parse_channels("rol,ay", hump.channels)
    v = View(hump, "chase", 160, 120, 10, times=np.array([2.4]), channels=("fz", "ay"))
    try:
        lines = v.hud_text(v.values(2.4))
        assert lines[1].startswith("Fz") and lines[1].endswith("kN")
        assert "lateral acceleration" in lines[3]
    finally:
        v.close()


def test_camera_notes_say_which_way_they_look(hump):
    from vehicle.render.cameras import CAMERAS, NOTES

    assert set(NOTES) == set(CAMERAS)
    assert "looking back" in NOTES["front"] and "image right" in NOTES["front"]
    v = View(hump, "corner", 160, 120, 10, times=np.array([1.0]))
    try:
        assert v.rig.note.startswith("corner: left wheels")
    finally:
        v.close()


# ---- cameras that frame the car, stills -------------------------------------------------
@pytest.mark.parametrize("cam, share, size", [("chase", 0.34, "width"), ("side", 0.60, "length"),
                                              ("top", 0.30, "length")])
def test_tracking_cameras_frame_the_car(lane_change, cam, share, size):
    """The car's body spans the share of the picture's width the camera is set for
    (render.cameras.FILL) within 25 % (its drawn width is the body's less its tapered sides;
    perspective), and stays there through the lane change (it is tracked)."""
    times = np.array([0.3, 1.0, 1.7])
    v = View(lane_change, cam, W, H, 10, times=times, hud=False, note=False)
    try:
        for t in times:
            cols = np.nonzero(np.isin(v.segmentation(float(t)), v.rm.body_geoms))[1]
            span = (cols.max() - cols.min() + 1) / W
            assert share * 0.75 < span < share * 1.25, f"{cam} t={t}: {span:.2f} of the width"
    finally:
        v.close()


def test_stills_written_at_evenly_spread_frames(lane_change, tmp_path):
    from PIL import Image

    from tests.test_render_video import decode

    out = tmp_path / "dlc.mp4"
    info = render(lane_change, out, camera="chase", width=160, height=120, fps=10,
                  t_start=0.5, t_end=1.5, stills=3)
    names = [p.rsplit("/", 1)[-1] for p in info["stills"]]
    assert names == ["dlc_still01_t0.50s.png", "dlc_still02_t1.00s.png",
                     "dlc_still03_t1.50s.png"]
    _, frames = decode(out)
    for p, k in zip(info["stills"], (0, 5, 10)):
        img = np.asarray(Image.open(p))
        assert img.shape == (120, 160, 3)
        assert np.abs(img.astype(int) - frames[k]).mean() < 6     # the same frame, encoded
    # at given times: the frames nearest them (frames every 0.1 s from 0.5 s), in time order
    info = render(lane_change, out, camera="chase", width=160, height=120, fps=10,
                  t_start=0.5, t_end=1.5, stills=[1.23, 0.56])
    names = [p.rsplit("/", 1)[-1] for p in info["stills"]]
    assert names == ["dlc_still01_t0.60s.png", "dlc_still02_t1.20s.png"]
    _, frames = decode(out)
    for p, k in zip(info["stills"], (1, 7)):
        img = np.asarray(Image.open(p)).astype(int)
        assert np.abs(img - frames[k]).mean() < 6
        assert np.abs(img - frames[k + 2]).mean() > np.abs(img - frames[k]).mean()


def test_render_command_options(hump, tmp_path, capsys):
    """--ghost, --channels, --stills from the command line; bad values are one-line errors
    naming what is valid, and no video is left behind."""
    from vehicle.render import commands

    src = tmp_path / "res"
    hump.save(src)
    ap = argparse.ArgumentParser()
    commands.add_render_arguments(ap)
    out = tmp_path / "h.mp4"
    args = ap.parse_args([str(src), "-o", str(out), "--width", "160", "--height", "120",
                          "--fps", "5", "--t-start", "2", "--t-end", "2.4", "--ghost", "ride",
                          "--channels", "roll,travel", "--stills", "2", "--panel"])
    assert commands.render(args) == 0
    assert out.exists() and len(list(tmp_path.glob("h_still*.png"))) == 2
    for bad, needle in ((["--ghost", "planar"], "planar model has no road"),
                        (["--ghost", "nofile.csv"], "one of planar, ride, auto"),
                        (["--channels", "rol"], "did you mean 'roll'"),
                        (["--stills", "-1"], "--stills -1"),
                        (["--stills-at", "0.1,9"], "9 s: outside the rendered frames, 0 ... 0.2"),
                        (["--stills-at", "0.1,x"], "comma-separated times"),
                        (["--stills-at", "0.1", "--stills", "2"], "give one of them"),
                        (["-o", str(tmp_path / "bad.webm")], "ends in .mp4, .mkv")):
        bad_out = tmp_path / "bad.mp4"
        args = ap.parse_args([str(src), "-o", str(bad_out), "--t-end", "0.2"] + bad)
        assert commands.render(args) == 2
        err = capsys.readouterr().err
        assert needle in err and err.count("\n") == 1, err
        assert not bad_out.exists() and not (tmp_path / "bad.webm").exists()
    # a folder that holds no result is not taken for a scenario name
    args = ap.parse_args([str(tmp_path), "-o", str(tmp_path / "x.mp4")])
    assert commands.render(args) == 2
    assert "a folder without result.npz" in capsys.readouterr().err


# ---- the user's body mesh ----------------------------------------------------------------------
def _box_obj(path, lx=2.0, ly=1.0, lz=0.6):
    from vehicle.render.parts import box_mesh

    v, f = box_mesh((lx / 2, ly / 2, lz / 2))
    with open(path, "w") as fh:
        fh.write("# a box\n")
        for p in v:
            fh.write(f"v {p[0]} {p[1]} {p[2] + 5.0}\n")
        for t in f:
            fh.write("f " + " ".join(str(i + 1) for i in t) + "\n")


def test_user_body_mesh_scaled_to_the_vehicle(tmp_path):
    """geometry.body_mesh: an OBJ (or binary STL) in any unit and origin is scaled to the
    body's length and width (height by their mean scale), centred over the axles' mid-point,
    its lowest point on the ground; bad files are named with the line at fault."""
    import struct

    from vehicle.params import ParameterError, load_preset
    from vehicle.render.carbody import MeshFileError, read_mesh, user_body_parts
    from vehicle.render.scene import car_shape
    from vehicle.tyres import make_tyre

    obj = tmp_path / "box.obj"
    _box_obj(obj)
    p = load_preset("sedan", overrides=[f"geometry.body_mesh={obj}"])
    assert p.raw["geometry"]["body_mesh"] == str(obj.resolve())
    shape = car_shape(p, make_tyre(p))
    part = user_body_parts(p.raw["geometry"]["body_mesh"], shape)[0]
    lo, hi = part.vertices.min(axis=0), part.vertices.max(axis=0)
    assert hi[0] - lo[0] == pytest.approx(p.raw["geometry"]["body_length"])
    assert hi[1] - lo[1] == pytest.approx(p.raw["geometry"]["body_width"])
    sx = p.raw["geometry"]["body_length"] / 2.0
    sy = p.raw["geometry"]["body_width"] / 1.0
    assert hi[2] - lo[2] == pytest.approx(0.6 * 0.5 * (sx + sy))
    assert 0.5 * (hi[0] + lo[0]) == pytest.approx(shape.x_mid)
    assert lo[2] == pytest.approx(shape.z_ground)
    # a binary STL of the same box reads to the same triangles
    v, f = read_mesh(obj)
    stl = tmp_path / "box.stl"
    with open(stl, "wb") as fh:
        fh.write(b"\0" * 80 + struct.pack("<I", len(f)))
        for t in f:
            fh.write(struct.pack("<3f", 0, 0, 0) + v[t].astype("<f4").tobytes() + b"\0\0")
    v2, f2 = read_mesh(stl)
    np.testing.assert_allclose(v2[f2], v[f], atol=1e-6)
    bad = tmp_path / "bad.obj"
    bad.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n")
    with pytest.raises(MeshFileError, match=r"bad.obj, line 4: face indices"):
        read_mesh(bad)
    with pytest.raises(ParameterError, match=r"geometry.body_mesh = 'nothere.obj'"):
        load_preset("sedan", overrides=["geometry.body_mesh=nothere.obj"])


def test_user_mesh_drawn_on_the_car(lane_change, tmp_path):
    """A result whose vehicle names a body mesh is drawn with it (one mesh geom on the
    chassis, the generated body gone)."""
    from vehicle.params import from_dict
    from vehicle.results import Result

    obj = tmp_path / "box.obj"
    _box_obj(obj)
    meta = dict(lane_change.meta)
    raw = dict(meta["vehicle"])
    raw["geometry"] = dict(raw["geometry"], body_mesh=str(obj))
    meta["vehicle"] = from_dict(raw).raw
    r = Result(channels=lane_change.channels, meta=meta, states=lane_change.states)
    v = View(r, "side", W, H, 10, times=np.array([1.0]), hud=False, note=False)
    try:
        import mujoco

        m = v.model
        meshes = [g for g in v.rm.body_geoms if m.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH]
        assert len(meshes) == 1 == len(v.rm.body_geoms)
        seg = v.segmentation(1.0)
        rows, cols = np.nonzero(np.isin(seg, v.rm.body_geoms))
        assert 0.45 * W < cols.max() - cols.min() < 0.75 * W      # a 4.5 m box at 60 %
    finally:
        v.close()


def test_generated_meshes_are_closed_and_face_outwards(hump):
    """Every mesh render/ makes (the body's paint, glass, roof and a van's upper body, the
    wheels' spokes, the ghost's outline and hoops, the lane lines, hump tint and triangles,
    the shadow) is a closed surface (each
    edge shared by two faces) with its faces wound outwards (positive enclosed volume, and
    render.parts.orient_consistently changes nothing): MuJoCo computes the normals that
    light them from the winding."""
    from vehicle.params import from_dict
    from vehicle.render import carbody, roadpaint
    from vehicle.render.ghost import ghost_parts
    from vehicle.render.parts import orient_consistently
    from vehicle.render.parts import Part
    from vehicle.render.scene import car_shape, disc_mesh, road_from_meta
    from vehicle.tyres import make_tyre

    params = from_dict(hump.meta["vehicle"])
    for van in (False, True):
        p = params.with_overrides(["mass.cg_height=0.80"]) if van else params
        shape = car_shape(p, make_tyre(p))
        assert shape.van == van
        parts = carbody.body_parts(shape) + carbody.wheel_parts(0.3, 0.2)
        names = [q.name for q in parts]
        assert "body_upper" in names                # paint over a van's load space, a
        assert ("body_rear_window" in names) != van     # saloon's C-pillars
        body, wheel = ghost_parts(carbody.shell_parts(parts), 0.3, 0.2)
        road = road_from_meta(hump.meta)
        parts += body + wheel + roadpaint.hump_paint_parts(road)
        parts += roadpaint.hump_tint_parts(road)
        parts += roadpaint.lane_parts(road, ((-1.75, False), (1.75, True)), 0.0, 40.0)
        v, f = disc_mesh(2.0, 0.8, 16)
        parts.append(Part("shadow", "mesh", vertices=v, faces=f))
        meshes = [q for q in parts if q.type == "mesh"]
        assert len(meshes) >= 10
        for q in meshes:
            v, f = np.asarray(q.vertices), np.asarray(q.faces)
            edges = np.sort(np.vstack([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
            _, counts = np.unique(edges, axis=0, return_counts=True)
            assert np.all(counts == 2), f"{q.name}: open or non-manifold edges"
            tri = v[f]
            vol = np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])).sum() / 6
            assert vol > 0, f"{q.name}: faces wound inwards (volume {vol})"
            assert np.array_equal(orient_consistently(v, f), f), f"{q.name}: mixed winding"


def test_drawn_detail_is_only_in_the_render_model(lane_change):
    """The simulated model carries none of what render/ draws (the body, wheels, road paint,
    shadows, ghost), and the render model replays the stored states into the same layout:
    the same qpos/qvel sizes and, at a stored state, the same chassis and wheel poses."""
    import mujoco

    from vehicle.scenario import load_scenario

    sim = load_scenario("lane_change_seed_80kmh").simulation()
    pm = sim.model
    drawn = [mujoco.mj_id2name(pm, mujoco.mjtObj.mjOBJ_GEOM, g) or "" for g in range(pm.ngeom)]
    assert not [n for n in drawn if n.startswith(("render_", "ghost", "car_"))
                or "_wheel_" in n or "_body_" in n]
    v = View(lane_change, "chase", 160, 120, 10, times=np.array([1.0]), ghost={
        k: lane_change[k] for k in ("time", "x", "y", "yaw")})
    try:
        rm = v.model
        assert (rm.nq, rm.nv, rm.na) == (pm.nq, pm.nv, pm.na)
        assert rm.ngeom > pm.ngeom + 20
        k = int(np.searchsorted(lane_change.states["time"], 1.0))
        pd = mujoco.MjData(pm)
        pd.qpos[:] = lane_change.states["qpos"][k]
        mujoco.mj_kinematics(pm, pd)
        v.pose(float(lane_change.states["time"][k]))
        for name in ["car/chassis"] + [f"car/{c}/wheel" for c in CORNERS]:
            bp = mujoco.mj_name2id(pm, mujoco.mjtObj.mjOBJ_BODY, name)
            br = mujoco.mj_name2id(rm, mujoco.mjtObj.mjOBJ_BODY, name)
            np.testing.assert_allclose(v.data.xpos[br], pd.xpos[bp], atol=1e-9)
            np.testing.assert_allclose(v.data.xquat[br], pd.xquat[bp], atol=1e-9)
    finally:
        v.close()


def test_hump_reads_as_a_hump(hump):
    """Approaching the split hump (chase view, 1.5 s): its tint bands are in view from foot
    to crest, each band a level of the rise (band k spans k/5 to (k+1)/5 of the 75 mm on the
    hump's profile), they cover the hump from the foot of its edge ramp (y_min - edge_ramp)
    to the road's edge, and the crest is drawn at least 40 levels brighter than the foot;
    the builder's heightfield copy of the hump is not drawn (the tint replaces it); from the
    corner camera the white triangles on its slopes are in view."""
    import mujoco

    from vehicle.render.roadpaint import HUMP_BANDS, TINT_LIFT, hump_tint_parts
    from vehicle.render.scene import road_from_meta

    road = road_from_meta(hump.meta)
    f = road.features[0]
    for k, part in enumerate(hump_tint_parts(road)):
        p = part.vertices
        above = p[:, 2] - road.height(p[:, 0], p[:, 1])
        assert np.allclose(above[above > 0], TINT_LIFT)          # its top sits on the hump
        rise = f.profile(p[:, 0] - f.x_start) / f.height
        step = 0.06      # one 5 cm sample on the steepest slope (4.6 deg): 5 % of the rise
        assert rise.min() >= k / HUMP_BANDS - step and rise.max() <= (k + 1) / HUMP_BANDS + step
        assert p[:, 1].min() == pytest.approx(f.y_min - f.edge_ramp)
        assert p[:, 1].max() == pytest.approx(0.5 * road.width)
    v = View(hump, "chase", W, H, 10, times=np.array([1.5]), hud=False, note=False)
    try:
        seg = v.segmentation(1.5)
        img = v.draw(1.5).astype(float)
        m = v.model
        ids = {mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g): g for g in range(m.ngeom)}
        lum = []
        for k in range(HUMP_BANDS):
            px = seg == ids[f"render_hump_tint_{k}"]
            assert px.sum() > 20, f"band {k} not in view"
            lum.append(img[px].mean())
        assert lum[-1] > lum[0] + 40, lum
        copy = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "road_patch_0_visual")
        assert v.gl.option.geomgroup[m.geom_group[copy]] == 0
        # a step has no tint: its drawn copy stays
        from vehicle.render.roadpaint import tinted
        from vehicle.road import Feature

        assert tinted(f, 4.0)
        assert not tinted(Feature("step", 10.0, 1.0, 0.05, ramp_length=0.1), 4.0)
    finally:
        v.close()
    v = View(hump, "corner", W, H, 10, times=np.array([2.3]), hud=False, note=False)
    try:
        seg = v.segmentation(2.3)
        paint = mujoco.mj_name2id(v.model, mujoco.mjtObj.mjOBJ_GEOM, "render_hump_paint")
        assert (seg == paint).sum() > 0.005 * NPX
    finally:
        v.close()

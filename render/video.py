"""Offscreen videos of saved results: the stored MuJoCo states are replayed, not re-simulated.

    from vehicle.render.video import render, render_side_by_side
    render(result, "out.mp4", camera="chase", width=640, height=480, fps=30)
    render(result, "out.mp4", ghost=planar_ghost(result), cones=[(30, 1.75), ...], panel=True)
    render_side_by_side(with_arb, without_arb, "cmp.mp4", labels=("ARB", "no ARB"))

Pipeline, per frame: the stored ``qpos`` at the frame time (linear between stored samples,
quaternions renormalised) is put into an MjData of the rebuilt model (vehicle.render.scene),
only the kinematics are computed, MuJoCo's offscreen renderer draws the 3-D view, the HUD
and the plot cursor are written into the frame, and the frame is piped to ffmpeg (mediapy
with the ffmpeg binary of imageio-ffmpeg, H.264 in mp4, or GIF). Frames are streamed: memory
does not grow with the length of the run.

Frame times are ``t_start + k / fps`` for ``k = 0 .. floor((t_end - t_start) fps)``, both
ends included (``t_start``, ``t_end`` default to the stored interval).

OpenGL: a context of our own (not mujoco.Renderer's, whose backend is fixed when mujoco is
first imported, glfw when MUJOCO_GL is unset, which fails without a display): ``MUJOCO_GL``
if set to egl or osmesa, else EGL (headless, Mesa llvmpipe on a CPU) then OSMesa.
"""
from __future__ import annotations

import math
import os
import time as _time
from pathlib import Path

import numpy as np

from vehicle.render.cameras import CAMERAS, CameraRig, project  # noqa: F401  (re-export)
from vehicle.conventions import CORNERS
from vehicle.render.ghost import GHOST_COLOUR_NAME, TRANSLUCENT_GROUP, ghost_arrays, ghost_state
from vehicle import display
from vehicle.render.overlay import (PlotPanel, channel_display, draw_steering_wheel,
                                    draw_text_box, format_value, hud_lines, members,
                                    overlay_for, seat_aw, text_box_size)
from vehicle.render.scene import LANES, SHADOW_LIFT, build_render_model

DEFAULT_PRESET = "ultrafast"  # x264: ~5-7 ms a 640x480 frame here (veryfast ~12, medium ~25)
DEFAULT_CRF = 23
#: containers of the H.264 stream (ffmpeg chooses by suffix)
VIDEO_SUFFIXES = (".mp4", ".mkv", ".mov", ".avi")
#: m of road drawn behind and ahead of the car per camera (View.cull); beyond, the flat
#: asphalt stands in for a drawn rough tile and lane lines are a few pixels at most
CULL = {"chase": (30.0, 90.0), "front": (90.0, 30.0), "driver": (10.0, 90.0),
        "top": (40.0, 40.0)}
CULL_DEFAULT = (60.0, 60.0)


#: the skybox gradient of mjcf/scene.xml (rgb1 up, rgb2 down)
SKY_TOP = np.array([0.55, 0.7, 0.9])
#: HUD items after which the steering-wheel gauge is drawn
STEER_ITEMS = ("steer", "steer_command", "steering_wheel_angle", "steer_wheels")
SKY_BOTTOM = np.array([0.95, 0.97, 1.0])


class RenderError(RuntimeError):
    """Rendering is impossible here (no OpenGL backend) or the result cannot be replayed."""


# ---- OpenGL ------------------------------------------------------------------------------
def gl_context(width: int, height: int):
    """An offscreen OpenGL context and the backend's name; see the module docstring."""
    want = os.environ.get("MUJOCO_GL", "").strip().lower()
    order = {"egl": ["egl", "osmesa"], "osmesa": ["osmesa"], "glfw": ["glfw"]}.get(
        want, ["egl", "osmesa"])
    errors = []
    for backend in order:
        try:
            if backend == "egl":
                from mujoco.egl import GLContext
            elif backend == "osmesa":
                from mujoco.osmesa import GLContext
            else:
                from mujoco.glfw import GLContext
            ctx = GLContext(width, height)
            return ctx, backend
        except Exception as exc:  # ImportError, RuntimeError, OpenGL errors
            errors.append(f"{backend}: {type(exc).__name__}: {exc}")
    raise RenderError("no offscreen OpenGL backend works here (" + "; ".join(errors) +
                      "). Headless rendering needs EGL (libEGL, Mesa) or OSMesa; after an "
                      "EGL failure start a fresh process with MUJOCO_GL=osmesa.")


class Offscreen:
    """A MuJoCo scene, GL context and offscreen buffer of one size (a lean mujoco.Renderer
    that chooses its own backend and can also render a segmentation pass)."""

    def __init__(self, model, width: int, height: int, max_geom: int | None = None,
                 sky: bool = True):
        import mujoco

        self._mj = mujoco
        if width > model.vis.global_.offwidth or height > model.vis.global_.offheight:
            raise ValueError(f"{width}x{height} exceeds the offscreen buffer "
                             f"{model.vis.global_.offwidth}x{model.vis.global_.offheight}")
        self.model, self.width, self.height = model, int(width), int(height)
        self.ctx, self.backend = gl_context(self.width, self.height)
        self.ctx.make_current()
        self.scene = mujoco.MjvScene(model, maxgeom=max_geom or max(1000, 2 * model.ngeom + 200))
        self.con = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_100)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self.con)
        self.rect = mujoco.MjrRect(0, 0, self.width, self.height)
        self.option = mujoco.MjvOption()
        self.option.geomgroup[TRANSLUCENT_GROUP] = 1
        self.seg_option = mujoco.MjvOption()
        self.seg_option.geomgroup[TRANSLUCENT_GROUP] = 0
        self._buf = np.empty((self.height, self.width, 3), np.uint8)
        # MuJoCo's skybox costs ~10 ms a 640x480 frame on llvmpipe (a textured sphere
        # filling the screen before everything else): drawn instead as a per-row gradient
        # into the pixels left black (no lit geom is exactly black: ambient light 0.45)
        self.sky = sky
        if sky:
            self.scene.flags[mujoco.mjtRndFlag.mjRND_SKYBOX] = 0

    def update(self, data, cam, segmentation: bool = False) -> None:
        """The scene of ``data`` seen by ``cam`` (for a segmentation pass: without the
        translucent parts)."""
        mj = self._mj
        mj.mjv_updateScene(self.model, data, self.seg_option if segmentation else self.option,
                           None, cam, mj.mjtCatBit.mjCAT_ALL, self.scene)

    def render(self, out: np.ndarray | None = None) -> np.ndarray:
        """RGB image (height, width, 3), row 0 at the top, into ``out`` if given."""
        mj = self._mj
        self.ctx.make_current()
        mj.mjr_render(self.rect, self.scene, self.con)
        mj.mjr_readPixels(self._buf, None, self.rect, self.con)
        if out is None:
            out = np.empty_like(self._buf)
        np.copyto(out, self._buf[::-1])
        if self.sky:
            self._fill_sky(out)
        return out

    def _fill_sky(self, img: np.ndarray) -> None:
        cam = self.scene.camera[0]
        f, u = np.asarray(cam.forward, float), np.asarray(cam.up, float)
        tan_half = cam.frustum_top / cam.frustum_near if cam.frustum_near else 0.4142
        yn = (0.5 * self.height - (np.arange(self.height) + 0.5)) * (2 * tan_half / self.height)
        d = f[None, :] + yn[:, None] * u[None, :]
        sin_el = d[:, 2] / np.linalg.norm(d, axis=1)
        top, horizon, bottom = SKY_TOP, 0.5 * (SKY_TOP + SKY_BOTTOM), SKY_BOTTOM
        rows = np.where(sin_el[:, None] >= 0, horizon + (top - horizon) * sin_el[:, None],
                        horizon - (bottom - horizon) * sin_el[:, None])
        rows = (255 * rows + 0.5).astype(np.uint8)
        # rows looking more than ~6 deg down meet the floor (render model: 400 m x 800 m)
        cand = np.nonzero(sin_el > -0.1)[0]
        if cand.size == 0:
            return
        r0, r1 = int(cand[0]), int(cand[-1]) + 1
        sub = img[r0:r1]
        black = (sub[..., 0] | sub[..., 1] | sub[..., 2]) == 0
        full = black.all(axis=1)
        sub[full] = rows[r0:r1][full][:, None, :]
        for r in np.nonzero(black.any(axis=1) & ~full)[0]:
            sub[r, black[r]] = rows[r0 + r]

    def segmentation(self) -> np.ndarray:
        """Geom id per pixel (-1: no geom), row 0 at the top, for the current scene."""
        mj = self._mj
        flags = self.scene.flags
        old = flags.copy()
        flags[mj.mjtRndFlag.mjRND_SEGMENT] = 1
        flags[mj.mjtRndFlag.mjRND_IDCOLOR] = 1
        try:
            self.ctx.make_current()
            mj.mjr_render(self.rect, self.scene, self.con)
            mj.mjr_readPixels(self._buf, None, self.rect, self.con)
        finally:
            np.copyto(flags, old)
        img = self._buf[::-1].astype(np.int64)
        seg = img[..., 0] + (img[..., 1] << 8) + (img[..., 2] << 16)
        lut = np.full(self.scene.ngeom + 2, -1, np.int64)
        for g in self.scene.geoms[:self.scene.ngeom]:
            if g.segid >= 0 and g.objtype == mj.mjtObj.mjOBJ_GEOM:
                lut[g.segid + 1] = g.objid
        return lut[np.clip(seg, 0, lut.size - 1)]

    def close(self) -> None:
        if self.con is not None:
            self.ctx.make_current()
            self.con.free()
            self.con = None
        if self.ctx is not None:
            self.ctx.free()
            self.ctx = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


# ---- replay ------------------------------------------------------------------------------
def frame_times(t_first: float, t_last: float, fps: float, t_start=None, t_end=None):
    """Frame instants; see the module docstring."""
    if not fps > 0:
        raise ValueError(f"fps = {fps}: must be > 0")
    a = t_first if t_start is None else max(float(t_start), t_first)
    b = t_last if t_end is None else min(float(t_end), t_last)
    if b < a:
        raise ValueError(f"empty time interval [{a}, {b}] (the result covers "
                         f"[{t_first}, {t_last}] s)")
    n = int(math.floor((b - a) * fps + 1e-6)) + 1
    return a + np.arange(n) / fps


class _Replay:
    """Stored states of one car of a result put back into an MjData, at any time."""

    def __init__(self, result, model):
        import mujoco

        st = result.states
        if "qpos" not in st or len(st.get("qpos", ())) == 0:
            raise RenderError("this result has no stored states to replay (run it with "
                              "record_states=True)")
        q = np.asarray(st["qpos"], float)
        ncars = int(result.meta.get("n_cars_in_model", 1) or 1)
        k = int(result.meta.get("car_index", 0) or 0)
        if q.shape[1] == model.nq * ncars and ncars > 1:   # one car of a fleet
            q = q[:, k * model.nq:(k + 1) * model.nq]
        if q.shape[1] != model.nq:
            raise RenderError(f"stored states have {q.shape[1]} positions, the rebuilt model "
                              f"{model.nq}: the result does not belong to this model")
        self.t = np.asarray(st.get("time", result.time), float)
        self.q = q
        quat = []
        for j in range(model.njnt):
            if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE:
                quat.append(model.jnt_qposadr[j] + 3)
            elif model.jnt_type[j] == mujoco.mjtJoint.mjJNT_BALL:
                quat.append(model.jnt_qposadr[j])
        self.quat = quat

    def qpos(self, t: float) -> np.ndarray:
        tt, q = self.t, self.q
        if tt.size == 1:
            return q[0].copy()
        i = int(np.clip(np.searchsorted(tt, t, side="right") - 1, 0, tt.size - 2))
        w = float(np.clip((t - tt[i]) / (tt[i + 1] - tt[i]), 0.0, 1.0))
        if w < 1e-9:
            return q[i].copy()
        if w > 1 - 1e-9:
            return q[i + 1].copy()
        a, b = q[i], q[i + 1].copy()
        for adr in self.quat:
            if np.dot(a[adr:adr + 4], b[adr:adr + 4]) < 0:
                b[adr:adr + 4] *= -1
        out = (1 - w) * a + w * b
        for adr in self.quat:
            out[adr:adr + 4] /= np.linalg.norm(out[adr:adr + 4])
        return out


def quat_zyx(yaw: float, pitch: float, roll: float) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of ISO z-y-x Euler angles (vehicle.conventions)."""
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    return np.array([cy * cp * cr + sy * sp * sr, cy * cp * sr - sy * sp * cr,
                     cy * sp * cr + sy * cp * sr, sy * cp * cr - cy * sp * sr])


def _quat_mul(a, b) -> np.ndarray:
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return np.array([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2])


class View:
    """One result drawn by one offscreen renderer: model, replay, camera, ghost, HUD.

    ``channels``: the HUD's items (overlay names; default the manoeuvre's,
    vehicle.render.overlay.overlay_for). ``note``: write which way the camera looks in the
    bottom-left corner. ``draw(t, out)`` renders the frame at time ``t`` into ``out``
    (height x width x 3).
    """

    def __init__(self, result, camera: str = "chase", width: int = 640, height: int = 480,
                 fps: float = 30, times=None, cones=None, ghost=None, lanes=LANES,
                 antialias: bool = False, hud: bool = True, label: str | None = None,
                 distance: float | None = None, elevation: float | None = None,
                 channels=None, note: bool = True, shadows: bool = False):
        import mujoco

        from vehicle.render.cameras import CarSize, hump_side

        if camera not in CAMERAS:
            raise ValueError(f"camera {camera!r}: choose one of {', '.join(CAMERAS)}")
        self._mj = mujoco
        self.result = result
        self.ghost = ghost_arrays(ghost) if ghost is not None else None
        self.rm = build_render_model(result, cones=cones, ghost=self.ghost is not None,
                                     lanes=lanes, antialias=antialias,
                                     max_width=width, max_height=height, shadows=shadows)
        self.model = self.rm.model
        self.data = mujoco.MjData(self.model)
        self.replay = _Replay(result, self.model)
        self.overlay = overlay_for(result, channels)
        self.hud_items = self.overlay.hud
        ch = result.channels
        self.ch_t = np.asarray(ch["time"], float)
        self.derived = self.derived_channels(self.overlay.hud + self.overlay.panel)
        #: the steering-wheel gauge (overlay.draw_steering_wheel), drawn with the HUD where
        #: it shows steer
        self.wheel_gauge = "steering_wheel_angle" in ch and any(
            it in STEER_ITEMS for it in self.hud_items)
        wanted = {"time", "speed", "yaw"} | {c for it in self.hud_items for c in members(it)}
        if self.wheel_gauge:
            wanted.add("steering_wheel_angle")
        self.ch = {k: np.asarray(ch[k], float) for k in wanted if k in ch}
        self.ch.update({k: v for k, v in self.derived.items() if k in wanted})
        if times is None:
            times = frame_times(self.replay.t[0], self.replay.t[-1], fps)
        self.times = np.asarray(times, float)
        path = np.column_stack([np.interp(self.times, self.ch_t, ch["x"]),
                                np.interp(self.times, self.ch_t, ch["y"])])
        size = CarSize.of(self.rm.params, self.rm.wheel_radius)
        self.rig = CameraRig(camera, self.model, fps, path_xy=path, aspect=width / height,
                             distance=distance, elevation=elevation, size=size,
                             side=hump_side(self.rm.road))
        self.hud, self.label, self.note = hud, label, note
        self.width, self.height = int(width), int(height)
        if camera == "wheel":   # the body shell hides the wheel's top half: see through it
            for g in self.rm.body_geoms:
                self.model.geom_rgba[g, 3] = min(self.model.geom_rgba[g, 3], 0.3)
        self.gl = Offscreen(self.model, self.width, self.height)
        self.font_size = max(9, int(round(self.height / 40)))
        self.ride_height = float(self.rm.params.cg_height)

    def derived_channels(self, items) -> dict:
        """Channels the overlay asks for that are derived from the stored states
        (vehicle.render.overlay.DERIVED), on the result's channel time base."""
        out = {}
        if "seat_aw" in items:
            t, aw = seat_aw(self.result, self.model, self.rm.params, self.rm.chassis)
            out["seat_aw"] = np.interp(self.ch_t, t, aw)
        return out

    # values of the HUD channels at t
    def values(self, t: float) -> dict:
        return {k: float(np.interp(t, self.ch_t, v)) for k, v in self.ch.items()}

    def _pose_ghost(self, t: float) -> None:
        d, rm = self.data, self.rm
        g = ghost_state(self.ghost, t)
        x, y, yaw = g["x"], g["y"], g["yaw"]
        z = g.get("z")
        if z is None:
            z = self.ride_height + float(np.asarray(rm.road.height(
                np.array([x]), np.array([y]))).ravel()[0])
        q = quat_zyx(yaw, g.get("pitch", 0.0), g.get("roll", 0.0))
        p = np.array([x, y, z])
        d.mocap_pos[rm.ghost_mocap] = p
        d.mocap_quat[rm.ghost_mocap] = q
        R = np.empty(9)
        self._mj.mju_quat2Mat(R, q)
        R = R.reshape(3, 3)
        for c, k in rm.ghost_wheel_mocaps.items():
            centre = rm.corner_pos[c] + np.array([0.0, 0.0, g.get(f"travel_{c}", 0.0)])
            d.mocap_pos[k] = p + R @ centre
            steer = g.get(f"steer_{c}", 0.0)
            d.mocap_quat[k] = _quat_mul(q, (math.cos(steer / 2), 0.0, 0.0, math.sin(steer / 2)))

    def _pose_shadows(self) -> None:
        """The ground shadow and the contact patches (render.scene.add_ground_shadows) on the
        road under the body and under each wheel centre, after the kinematics."""
        d, rm = self.data, self.rm
        pts = np.vstack([d.xpos[rm.chassis]] + [d.xpos[rm.wheels[c]] for c in CORNERS])
        z = np.asarray(rm.road.height(pts[:, 0], pts[:, 1]), float) + SHADOW_LIFT
        R = d.xmat[rm.chassis].reshape(3, 3)
        yaw = math.atan2(R[1, 0], R[0, 0])
        d.mocap_pos[rm.shadow_mocap] = (pts[0, 0], pts[0, 1], z[0])
        d.mocap_quat[rm.shadow_mocap] = (math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2))
        for k, c in enumerate(CORNERS, 1):
            axis = d.xmat[rm.wheels[c]].reshape(3, 3)[:, 1]          # the spin axis
            heading = math.atan2(-axis[0], axis[1])
            i = rm.patch_mocaps[c]
            d.mocap_pos[i] = (pts[k, 0], pts[k, 1], z[k])
            d.mocap_quat[i] = (math.cos(heading / 2), 0.0, 0.0, math.sin(heading / 2))

    def pose(self, t: float) -> dict:
        """Set the model's state to time ``t``; returns the HUD channel values."""
        mj, m, d = self._mj, self.model, self.data
        d.qpos[:] = self.replay.qpos(t)
        if self.ghost is not None:
            self._pose_ghost(t)
        mj.mj_kinematics(m, d)
        if self.rm.shadow_mocap >= 0:
            self._pose_shadows()
            mj.mj_kinematics(m, d)      # the mocap bodies' frames (cheap: no dynamics)
        mj.mj_comPos(m, d)
        mj.mj_camlight(m, d)
        return self.values(t)

    def cull(self, x: float) -> None:
        """Leave out the road's lane-line chunks and drawn patches beyond the camera's
        CULL distances behind and ahead of the car at ``x`` (MuJoCo draws every geom of the
        scene; a 600 m rough road's drawn tiles cost 25 ms a frame). Cameras that see the
        whole path (trackside) keep everything."""
        if self.rig.kind == "trackside" or not len(self.rm.cullable):
            return
        behind, ahead = CULL.get(self.rig.kind, CULL_DEFAULT)
        ids, lo, hi = self.rm.cullable.T
        near = (hi > x - behind) & (lo < x + ahead)
        self.model.geom_group[ids.astype(int)] = np.where(near, 2, 3)

    def camera(self, vals: dict):
        pos = self.data.xpos[self.rm.chassis]
        self.cull(float(pos[0]))
        wheels = self.data.xpos[[self.rm.wheels[c] for c in CORNERS]]
        return self.rig.update(pos, vals.get("yaw", 0.0), wheels)

    def hud_text(self, vals: dict) -> list[str]:
        """The HUD's lines for channel values ``vals`` (vehicle.render.overlay.hud_lines)."""
        return hud_lines(vals, self.hud_items)

    def draw(self, t: float, out: np.ndarray | None = None) -> np.ndarray:
        vals = self.pose(t)
        self.gl.update(self.data, self.camera(vals))
        out = self.gl.render(out)
        corner = "tr"
        if self.hud:
            lines = self.hud_text(vals)
            draw_text_box(out, lines, "tl", self.font_size)
            if self.label and (text_box_size(lines, self.font_size)[0] + text_box_size(
                    [self.label], self.font_size)[0] + 12 > self.width):
                corner = "bl"       # no room beside the HUD
        if self.label:
            draw_text_box(out, [self.label], corner, self.font_size, colour=(255, 230, 120))
        size = max(8, int(round(0.85 * self.font_size)))
        if self.note:
            draw_text_box(out, [self.rig.note], "br" if corner == "bl" else "bl", size,
                          colour=(225, 225, 225), shade=0.55)
        if self.hud and self.wheel_gauge:
            # above the note's place when that is bottom right (whether drawn or not: views
            # side by side keep their gauges level)
            lift = text_box_size([self.rig.note], size)[1] + 4 if corner == "bl" else 0
            self._draw_wheel_gauge(out, vals["steering_wheel_angle"], lift)
        return out

    def wheel_gauge_centre(self, lift: int = 0) -> tuple[float, float, float]:
        """(column, row, radius) [px] of the steering-wheel gauge: bottom right, above its
        caption (and ``lift`` px higher, above the camera note when that is there)."""
        radius = max(10.0, self.height / 16)
        cap_h = text_box_size(["x"], self.font_size)[1]
        lw = max(2.0, 0.16 * radius)
        col = self.width - 4 - (radius + lw) - 6
        row = self.height - 4 - lift - cap_h - 6 - (radius + lw)
        return col, row, radius

    @staticmethod
    def _caption(angle: float) -> str:
        d = channel_display("steering_wheel_angle")
        return (f"steering wheel {format_value(d(angle), d.unit).strip()}"
                f"{display.pretty_unit(d.unit)}")

    def _draw_wheel_gauge(self, out: np.ndarray, angle: float, lift: int) -> None:
        draw_text_box(out, [self._caption(angle)], "br", self.font_size, inset=lift)
        col, row, radius = self.wheel_gauge_centre(lift)
        draw_steering_wheel(out, angle, (col, row), radius)

    def segmentation(self, t: float) -> np.ndarray:
        """Geom ids per pixel at time ``t`` (advances the camera filters like ``draw``);
        translucent parts (render.ghost.TRANSLUCENT_GROUP) are left out: they hide nothing."""
        vals = self.pose(t)
        self.gl.update(self.data, self.camera(vals), segmentation=True)
        return self.gl.segmentation()

    def close(self) -> None:
        self.gl.close()


# ---- encoding ----------------------------------------------------------------------------
def _mediapy():
    import imageio_ffmpeg
    import mediapy

    mediapy.set_ffmpeg(imageio_ffmpeg.get_ffmpeg_exe())
    return mediapy


def check_output(path) -> Path:
    """``path`` as a Path if its suffix names a video container (VIDEO_SUFFIXES, or .gif),
    else a ValueError saying which are."""
    path = Path(path)
    if path.suffix.lower() not in VIDEO_SUFFIXES + (".gif",):
        raise ValueError(f"{path}: a video file ends in {', '.join(VIDEO_SUFFIXES)} (H.264) "
                         "or .gif")
    return path


class VideoSink:
    """Streams frames to ffmpeg: H.264 (``crf``, x264 ``preset``) or GIF (by suffix)."""

    def __init__(self, path, shape: tuple[int, int], fps: float, gif: bool | None = None,
                 crf: float = DEFAULT_CRF, preset: str = DEFAULT_PRESET):
        path = check_output(path)
        gif = path.suffix.lower() == ".gif" if gif is None else bool(gif)
        if gif and path.suffix.lower() != ".gif":
            raise ValueError(f"{path}: a GIF needs the .gif suffix")
        if not gif and path.suffix.lower() == ".gif":
            raise ValueError(f"{path}: the .gif suffix with gif=False")
        h, w = shape
        if not gif and (h % 2 or w % 2):
            raise ValueError(f"H.264 (yuv420p) needs even frame sizes, got {w}x{h}")
        path.parent.mkdir(parents=True, exist_ok=True)
        media = _mediapy()
        if gif:   # one palette per frame: streamed (a global palette makes ffmpeg buffer
            # every frame); this -vf comes after mediapy's and replaces it
            self.writer = media.VideoWriter(
                path, shape, fps=fps, codec="gif",
                ffmpeg_args=["-vf", "split[s0][s1];[s0]palettegen=stats_mode=single[p];"
                                    "[s1][p]paletteuse=new=1"])
        else:
            self.writer = media.VideoWriter(path, shape, fps=fps, codec="h264", crf=crf,
                                            ffmpeg_args=["-preset", preset])
        self.path, self.gif = path, gif
        self.writer.__enter__()
        self.wait_s = 0.0

    def add(self, frame: np.ndarray) -> None:
        t0 = _time.perf_counter()
        self.writer.add_image(frame)
        self.wait_s += _time.perf_counter() - t0

    def close(self) -> None:
        t0 = _time.perf_counter()
        self.writer.__exit__(None, None, None)
        self.wait_s += _time.perf_counter() - t0


def _even(n: int) -> int:
    return int(n) + (int(n) % 2)


def _panel_for(series, times, height, width, channels):
    return PlotPanel(series, float(times[0]), float(times[-1]), width, height,
                     channels=channels)


def still_indices(n_frames: int, n_stills: int) -> np.ndarray:
    """Frame indices of ``n_stills`` stills evenly spread over ``n_frames`` (ends included)."""
    if n_stills <= 0 or n_frames <= 0:
        return np.zeros(0, int)
    return np.unique(np.round(np.linspace(0, n_frames - 1, min(n_stills, n_frames)))
                     .astype(int))


def still_frames(times: np.ndarray, stills) -> np.ndarray:
    """Frame indices of the stills: ``stills`` an int N (N frames evenly spread,
    :func:`still_indices`) or a sequence of times [s] (the frame nearest each; a time more
    than half a frame outside the frames' interval is a ValueError naming the interval)."""
    if np.isscalar(stills):
        return still_indices(len(times), int(stills))
    at = np.asarray([float(x) for x in stills], float)
    if at.size == 0:
        return np.zeros(0, int)
    half = 0.5 * (times[1] - times[0]) if len(times) > 1 else 1e-9
    bad = at[(at < times[0] - half) | (at > times[-1] + half) | ~np.isfinite(at)]
    if bad.size:
        raise ValueError(f"still time(s) {', '.join(f'{x:g}' for x in bad)} s: outside the "
                         f"rendered frames, {times[0]:g} ... {times[-1]:g} s")
    return np.unique(np.abs(times[None, :] - at[:, None]).argmin(axis=1))


def _still_path(out, k: int, t: float) -> Path:
    out = Path(out)
    return out.with_name(f"{out.stem}_still{k + 1:02d}_t{t:.2f}s.png")


def _run(views, panel, out, fps, gif, crf, preset, stills=0) -> dict:
    """Draw every frame of ``views`` side by side (+ panel) and stream it to ``out``; save
    ``stills`` of them (:func:`still_frames`) as PNG files beside it."""
    from PIL import Image

    times = views[0].times
    if (stills if np.isscalar(stills) else len(stills)) and out is None:
        raise ValueError("stills need an output path to be written beside")
    written = []
    h = views[0].height
    widths = [v.width for v in views] + ([panel.width] if panel is not None else [])
    frame = np.zeros((h, sum(widths), 3), np.uint8)
    cols = np.cumsum([0] + widths)
    sink = None
    draw_s = 0.0
    try:
        keep = {int(i): k for k, i in enumerate(still_frames(times, stills))}
        if out is not None:
            sink = VideoSink(out, frame.shape[:2], fps, gif, crf, preset)
        t0 = _time.perf_counter()
        for j, t in enumerate(times):
            a = _time.perf_counter()
            for i, v in enumerate(views):
                v.draw(float(t), frame[:, cols[i]:cols[i + 1]])
            if panel is not None:
                panel.draw(float(t), frame[:, cols[-2]:cols[-1]])
            draw_s += _time.perf_counter() - a
            if sink is not None:
                sink.add(frame)
            if j in keep:
                path = _still_path(out, keep[j], float(t))
                path.parent.mkdir(parents=True, exist_ok=True)
                Image.fromarray(frame).save(path)
                written.append(str(path))
    finally:
        backend = views[0].gl.backend
        c, rig = views[0].rig.cam, views[0].rig
        cam = {"kind": rig.kind, "lookat": [float(x) for x in c.lookat],
               "distance": float(c.distance), "azimuth": float(c.azimuth),
               "elevation": float(c.elevation), "fovy": rig.fovy}
        if sink is not None:
            sink.close()
        for v in views:
            v.close()
    wall = _time.perf_counter() - t0
    n = len(times)
    return {"path": str(out) if out is not None else None, "frames": int(n), "fps": fps,
            "width": int(frame.shape[1]), "height": int(frame.shape[0]),
            "t_start": float(times[0]), "t_end": float(times[-1]), "wall_s": wall,
            "render_fps": n / wall if wall > 0 else None,
            "draw_ms_per_frame": 1e3 * draw_s / n,
            "encode_wait_ms_per_frame": 1e3 * sink.wait_s / n if sink else 0.0,
            "backend": backend, "camera": cam, "stills": written}


# ---- entry points ------------------------------------------------------------------------
def render(result, out: str | Path, camera: str = "chase", width: int = 640, height: int = 480,
           fps: int = 30, hud: bool = True, gif: bool | None = None, *, ghost=None,
           cones=None, panel: bool = False, channels=None, panel_channels=None,
           panel_width: int | None = None, t_start: float | None = None,
           t_end: float | None = None, lanes=LANES, antialias: bool = False,
           label: str | None = None, ghost_label: str | None = "ghost",
           distance: float | None = None, elevation: float | None = None,
           stills=0, note: bool = True, shadows: bool = False,
           crf: float = DEFAULT_CRF, preset: str = DEFAULT_PRESET) -> dict:
    """Render ``result`` (a Result with stored states) to ``out`` (.mp4, or .gif).

    ``width`` x ``height`` is the 3-D view; ``panel=True`` adds channel plots to its right
    (``panel_width``, default 0.6 ``width``). ``channels``: the HUD's and the panel's items
    (vehicle.render.overlay; default: the manoeuvre's); ``panel_channels`` the panel's
    alone. ``ghost``: ghost arrays (vehicle.render.ghost) drawn as a translucent, outlined
    car; with the model's ``channels`` in them, the panel shows the model's curves dashed.
    ``cones``: [(x, y), ...]. ``camera`` one of :data:`CAMERAS`. ``stills``: also write
    that many frames, evenly spread over the interval, as PNG files beside ``out``
    (``<stem>_still01_t2.40s.png``), or a sequence of times [s]: the frames nearest them. ``shadows``: real shadows of the car (a shadow map;
    about 2.5x the drawing time on a CPU; without it the car has a drawn footprint shadow
    and contact patches). Returns frame statistics, timings, the stills' paths
    and ``camera``: the (last) free-camera parameters, for :func:`project`.
    """
    ghost = ghost_arrays(ghost) if ghost is not None else None
    view = View(result, camera, width, height, fps,
                times=_times(result, fps, t_start, t_end), cones=cones, ghost=ghost,
                lanes=lanes, antialias=antialias, hud=hud,
                label=_label(label, ghost_label if ghost is not None else None),
                distance=distance, elevation=elevation, channels=channels, note=note,
                shadows=shadows)
    pnl = None
    if panel:
        series = [("MuJoCo" if ghost is not None else "", dict(result.channels,
                                                              **view.derived))]
        if ghost is not None and ghost.get("channels"):
            series.append((ghost_label or "ghost", ghost["channels"]))
        pnl = _panel_for(series, view.times, height, _even(panel_width or 0.6 * width),
                         panel_channels or view.overlay.panel)
    return _run([view], pnl, out, fps, gif, crf, preset, stills)


def render_side_by_side(result_a, result_b, out: str | Path, labels=("A", "B"),
                        camera: str = "front", width: int = 480, height: int = 360,
                        fps: int = 30, hud: bool = True, gif: bool | None = None, *,
                        panel: bool = True, channels=None, panel_channels=None,
                        panel_width: int | None = None, t_start=None, t_end=None, cones=None,
                        lanes=LANES, antialias: bool = False, distance=None, elevation=None,
                        stills=0, shadows: bool = False, crf: float = DEFAULT_CRF,
                        preset: str = DEFAULT_PRESET) -> dict:
    """Two results in one video, side by side in lockstep (e.g. with and without the
    anti-roll bar over a split hump), each ``width`` x ``height``, over their common time
    interval; ``panel`` adds both results' channels overlaid, on the right (``channels``
    and ``panel_channels`` as in :func:`render`, default the first result's manoeuvre)."""
    ta, tb = _state_span(result_a), _state_span(result_b)
    lo = max(ta[0], tb[0], -math.inf if t_start is None else t_start)
    hi = min(ta[1], tb[1], math.inf if t_end is None else t_end)
    times = frame_times(lo, hi, fps)
    views = []
    try:
        for r, lab in zip((result_a, result_b), labels):
            views.append(View(r, camera, width, height, fps, times=times, cones=cones,
                              lanes=lanes, antialias=antialias, hud=hud, label=lab,
                              distance=distance, elevation=elevation, channels=channels,
                              note=not views, shadows=shadows))
    except Exception:
        for v in views:
            v.close()
        raise
    pnl = None
    if panel:
        series = [(lab, dict(v.result.channels, **v.derived)) for lab, v in zip(labels, views)]
        pnl = _panel_for(series, times, height, _even(panel_width or 0.75 * width),
                         panel_channels or views[0].overlay.panel)
    return _run(views, pnl, out, fps, gif, crf, preset, stills)


def iter_frames(result, camera: str = "chase", width: int = 320, height: int = 240,
                fps: int = 30, *, segmentation: bool = False, t_start=None, t_end=None,
                **view_kw):
    """Yield ``(t, frame)`` of the 3-D view (HUD included) without encoding; with
    ``segmentation=True`` the frames are geom ids per pixel instead. For tests and
    benchmarks; each frame array is reused, copy it to keep it."""
    view = View(result, camera, width, height, fps, times=_times(result, fps, t_start, t_end),
                **view_kw)
    buf = np.empty((height, width, 3), np.uint8)
    try:
        for t in view.times:
            yield float(t), (view.segmentation(float(t)) if segmentation
                             else view.draw(float(t), buf))
    finally:
        view.close()


def _state_span(result) -> tuple[float, float]:
    t = result.states.get("time") if result.states else None
    if t is None or len(t) == 0:
        raise RenderError("this result has no stored states to replay (run it with "
                          "record_states=True)")
    return float(t[0]), float(t[-1])


def _times(result, fps, t_start, t_end):
    a, b = _state_span(result)
    return frame_times(a, b, fps, t_start, t_end)


def _label(label, ghost_label):
    parts = [p for p in (label, f"{ghost_label} ({GHOST_COLOUR_NAME})" if ghost_label
                         else None) if p]
    return "  ".join(parts) or None


def model_for(result):
    """The render MjModel of a result (one car) and its vehicle parameters."""
    rm = build_render_model(result)
    return rm.model, rm.params


__all__ = ["CAMERAS", "Offscreen", "RenderError", "View", "VideoSink", "frame_times",
           "gl_context", "iter_frames", "model_for", "project", "render",
           "render_side_by_side"]

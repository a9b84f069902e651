"""What is drawn over or beside the 3-D view: the HUD text, the camera's note and the panel
of channel plots, and which channels they show.

Which channels (:func:`overlay_for`): chosen by the manoeuvre the result comes from
(:func:`manoeuvre`, from its scenario's metrics, road and course, else from its channels),
or given (``--channels``). Per manoeuvre (:data:`OVERLAYS`):

* hump (and ride over a rough road): heave, pitch, roll, the four suspension travels, seat
  a_w;
* lane change (ISO 3888, the seed's, sine with dwell): steer, ay, yaw rate, side-slip, roll;
* cornering (steady state, step steer): the same;
* braking: speed, ax, pitch, the travels;
* otherwise: speed, ax, ay, yaw rate, roll.

A name in a channel list is a result channel (vehicle.results), a group of them drawn
together (:data:`GROUPS`: ``travel`` = travel_fl ... travel_rr, ``fz``, ``steer_wheels``), or
a channel derived here from the stored states (:data:`DERIVED`: ``seat_aw``, the running
1 s r.m.s. of the Wk-weighted vertical acceleration at the driver's seat, vehicle.comfort).

Labels and units: vehicle.display, from the channel schema (vehicle.results): degrees,
km/h, mm, kN at this edge, SI inside.

Where the HUD shows steer (a lane change, cornering, or ``--channels`` naming a steer
channel) and the result has the driver's ``steering_wheel_angle``, a steering-wheel gauge
(:func:`draw_steering_wheel`) in the bottom-right corner turns with it, captioned with the
angle: a road-wheel angle of 2-3 deg is invisible on the car, the steering wheel's 40 deg
are not.

Drawing: the HUD is a few lines of text in a darkened box (DejaVu Sans Mono from
matplotlib's fonts; glyphs rendered once by PIL, then composed with numpy, ~1 ms a frame).
The panel is drawn by matplotlib ONCE, for the whole rendered interval, into a background
image; per frame only the time cursor and a dot at each curve's current value are written
into a copy of it (numpy, about 0.1 ms).
"""
from __future__ import annotations

import math
import os
import textwrap
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from vehicle import display
from vehicle.conventions import CORNERS, GRAVITY

#: groups of channels drawn together (one HUD line pair, one panel axes)
GROUPS = {"travel": tuple(f"travel_{c}" for c in CORNERS),
          "fz": tuple(f"fz_{c}" for c in CORNERS),
          "steer_wheels": ("steer_fl", "steer_fr")}
#: channels derived here from the stored states: name -> (label, SI unit)
DERIVED = {"seat_aw": ("seat a_w", "m/s^2")}
SEAT_AW_TAU = 1.0     # s, running r.m.s. (ISO 2631-1 6.3.1)


@dataclass(frozen=True)
class Overlay:
    """The channels of the HUD and of the panel (names or GROUPS keys), and why."""

    kind: str
    hud: tuple[str, ...]
    panel: tuple[str, ...]


_LATERAL = ("steer", "ay", "yaw_rate", "side_slip", "roll")
OVERLAYS = {
    "hump": Overlay("hump", ("heave", "pitch", "roll", "travel", "seat_aw"),
                    ("heave", "pitch", "roll", "travel", "seat_aw")),
    "lane_change": Overlay("lane_change", _LATERAL, _LATERAL),
    "cornering": Overlay("cornering", _LATERAL, _LATERAL),
    "braking": Overlay("braking", ("ax", "pitch", "travel"), ("speed", "ax", "pitch", "travel")),
    "straight": Overlay("straight", ("ax", "ay", "yaw_rate", "roll"),
                        ("speed", "ay", "yaw_rate", "roll")),
}
#: a scenario's [metrics] key (its start) -> manoeuvre
_METRIC_KINDS = {"hump": "hump", "ride": "hump", "lane_change": "lane_change",
                 "iso3888": "lane_change", "fmvss126_swd": "lane_change",
                 "iso7401_step": "cornering", "steady_state": "cornering",
                 "iso4138": "cornering", "fmvss126_sis": "cornering", "braking": "braking"}
#: Default panel channels (no manoeuvre known).
PANEL_CHANNELS = OVERLAYS["straight"].panel
SERIES_COLOURS = ("#1f4e9e", "#c2188f", "#2ca02c", "#8c564b")   # none near the red cursor
MEMBER_COLOURS = ("#1f4e9e", "#2ca02c", "#ff7f0e", "#8c564b")
SERIES_STYLES = ("-", "--", ":", "-.")
MIN_AXES_HEIGHT = 60    # px: a panel shows the first height // 60 of its channels
MIN_PANEL_WIDTH = 240   # px: narrower panels get fixed margins (labels may be cut)


def manoeuvre(result) -> str:
    """The kind of manoeuvre of ``result`` (an OVERLAYS key): from its scenario's metrics,
    then its road (features or roughness: a hump or ride run) and course (cones), then its
    channels (braking below -2 m/s^2; steering over 0.5 deg)."""
    meta = result.meta or {}
    raw = (meta.get("scenario") or {}).get("raw") or {}
    for key in raw.get("metrics") or {}:
        for prefix, kind in _METRIC_KINDS.items():
            if key.startswith(prefix):
                return kind
    road = meta.get("road") or {}
    if road.get("features") or road.get("roughness"):
        return "hump"
    if meta.get("cones") or raw.get("course"):
        return "lane_change"
    ch = result.channels
    if "ax" in ch and float(np.min(ch["ax"])) < -2.0:
        return "braking"
    if "steer" in ch and float(np.max(np.abs(ch["steer"]))) > math.radians(0.5):
        return "cornering"
    return "straight"


def parse_channels(text: str, available) -> tuple[str, ...]:
    """``--channels roll,ay,travel`` -> names, each a channel of the result, a group or a
    derived channel; a ValueError names the unknown ones and what is valid."""
    names = tuple(n.strip() for n in str(text).split(",") if n.strip())
    if not names:
        raise ValueError("--channels: give channel names separated by commas")
    valid = set(available) | set(GROUPS) | set(DERIVED)
    bad = [n for n in names if n not in valid]
    if bad:
        import difflib

        hints = []
        for b in bad:
            near = difflib.get_close_matches(b, sorted(valid), 1)
            hints.append(f"{b!r} (did you mean {near[0]!r}?)" if near else repr(b))
        raise ValueError(f"--channels: no channel {', '.join(hints)}; valid: the groups "
                         f"{', '.join(GROUPS)}, the derived {', '.join(DERIVED)} and the "
                         f"result's channels {', '.join(sorted(available))}")
    return names


def overlay_for(result, channels=None) -> Overlay:
    """The overlay of ``result``'s manoeuvre, or one showing ``channels`` (HUD and panel)."""
    if channels:
        names = tuple(channels)
        return Overlay("chosen", names, names)
    return OVERLAYS[manoeuvre(result)]


def members(item: str) -> tuple[str, ...]:
    """The channels an overlay item stands for (a group's members, or itself)."""
    return GROUPS.get(item, (item,))


def channel_display(name: str) -> display.Display:
    """Label, display unit and factor of a channel, a derived one included."""
    lab, unit = DERIVED.get(name, (None, None))
    return display.channel(name, labels={name: lab} if lab else None,
                           units={name: unit} if unit else None)


def seat_aw(result, model, params, chassis: int) -> tuple[np.ndarray, np.ndarray]:
    """(time, a_w): the running 1 s r.m.s. of the Wk-weighted vertical acceleration at the
    driver's seat (vehicle.comfort.SeatPoint) [m/s^2], at the stored-state times, from the
    stored states of ``result`` in ``model`` (the render model: the physics model's state
    layout), whose car's chassis is body ``chassis`` (under its free joint)."""
    import mujoco

    from vehicle import comfort

    st = result.states
    root = model.body_rootid[chassis]
    free = [j for j in range(model.njnt) if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE
            and model.body_rootid[model.jnt_bodyid[j]] == root]
    if not free or "qvel" not in st or "qpos" not in st:
        raise ValueError("seat a_w needs the stored qpos and qvel of the car's free joint")
    j = free[0]
    q0, v0, body = int(model.jnt_qposadr[j]), int(model.jnt_dofadr[j]), model.jnt_bodyid[j]
    r = comfort.SeatPoint().body_offset(params)
    if body != chassis:     # the seat in the free body's frame
        r = model.body_pos[chassis] + comfort.quat_to_mat(model.body_quat[chassis][None])[0] @ r
    qpos, qvel = np.asarray(st["qpos"]), np.asarray(st["qvel"])
    if qpos.shape[1] != model.nq:   # one car of a fleet
        k = int(result.meta.get("car_index", 0) or 0)
        qpos = qpos[:, k * model.nq:(k + 1) * model.nq]
        qvel = qvel[:, k * model.nv:(k + 1) * model.nv]
    t = np.asarray(st["time"], float)
    kin = comfort.point_kinematics(t, qpos[:, q0:q0 + 3], qpos[:, q0 + 3:q0 + 7],
                                   qvel[:, v0:v0 + 3], qvel[:, v0 + 3:v0 + 6], r)
    fs = 1.0 / float(np.median(np.diff(t)))
    return t, comfort.running_rms(comfort.weight(kin["acc"][:, 2], fs, "Wk"), fs, SEAT_AW_TAU)


@lru_cache(maxsize=8)
def font(size: int, bold: bool = False):
    from PIL import ImageFont

    try:
        import matplotlib

        name = "DejaVuSansMono-Bold.ttf" if bold else "DejaVuSansMono.ttf"
        return ImageFont.truetype(os.path.join(matplotlib.get_data_path(), "fonts", "ttf",
                                               name), size)
    except Exception:  # pragma: no cover - matplotlib is a dependency
        return ImageFont.load_default()


#: HUD number formats by display unit
_FORMATS = {"km/h": "{:5.1f}", "deg": "{:+6.2f}", "deg/s": "{:+6.2f}", "mm": "{:+6.1f}",
            "m/s^2": "{:+6.2f}", "kN": "{:5.2f}", "m": "{:7.2f}", "s": "{:6.2f}"}


#: quantities that have no sign (an r.m.s.): printed without one
UNSIGNED = ("seat_aw", "speed")


def format_value(value: float, unit: str, signed: bool = True) -> str:
    """A HUD number in display unit ``unit`` (fixed width, signed where a sign means)."""
    fmt = _FORMATS.get(unit, "{:+8.3g}")
    return (fmt if signed else fmt.replace("+", " ")).format(value)


def hud_lines(values: dict, items=OVERLAYS["straight"].hud) -> list[str]:
    """HUD text from channel values at one instant (SI, vehicle.results): time and speed,
    then one line per item with its label, value and display unit (a group of four corners
    on two lines, front and rear; ax and ay also in g); items without a value are left out."""
    lines = []
    if "time" in values:
        head = f"t {values['time']:6.2f} s"
        if "speed" in values:
            head += f"   v {values['speed'] * 3.6:5.1f} km/h"
        lines.append(head)
    rows = []
    for item in items:
        if item == "time" or (item == "speed" and "time" in values):
            continue
        chans = [c for c in members(item) if c in values]
        if not chans:
            continue
        if item in GROUPS:
            d = channel_display(chans[0])
            label = d.label.rsplit(" ", 1)[0]
            for pair in (chans[:2], chans[2:]):
                if pair:
                    txt = "  ".join(f"{c.rsplit('_', 1)[1].upper()} "
                                    f"{format_value(d(values[c]), d.unit)}" for c in pair)
                    rows.append((label, f"{txt} {display.pretty_unit(d.unit)}"))
                    label = ""
            continue
        d = channel_display(item)
        txt = (f"{format_value(d(values[item]), d.unit, item not in UNSIGNED)} "
               f"{display.pretty_unit(d.unit)}")
        if item in ("ay", "ax"):
            txt += f" ({values[item] / GRAVITY:+5.2f} g)"
        rows.append((d.label, txt))
    width = max((len(a) for a, _ in rows), default=0)
    lines += [f"{a:<{width}}  {b}" for a, b in rows]
    return lines


class _Glyphs:
    """Monospace glyph masks of one font size, rendered once: a text line is then a
    concatenation of cached masks (about 10x cheaper than PIL text drawing per frame)."""

    def __init__(self, size: int):
        from PIL import Image, ImageDraw

        self.font = font(size)
        self.cw = int(math.ceil(self.font.getlength("M")))
        self.lh = int(round(size * 1.3))
        self._img, self._draw = Image, ImageDraw
        self._cache: dict[str, np.ndarray] = {}

    def glyph(self, ch: str) -> np.ndarray:
        g = self._cache.get(ch)
        if g is None:
            img = self._img.new("L", (self.cw, self.lh), 0)
            self._draw.Draw(img).text((0, 0), ch, fill=255, font=self.font)
            g = self._cache[ch] = np.asarray(img, dtype=np.uint16)
        return g

    def mask(self, text: str) -> np.ndarray:
        return np.hstack([self.glyph(c) for c in text]) if text else np.zeros((self.lh, 0))


@lru_cache(maxsize=8)
def _glyphs(size: int) -> _Glyphs:
    return _Glyphs(size)


def text_box_size(lines: list[str], size: int, margin: int = 4) -> tuple[int, int]:
    """(width, height) in pixels of :func:`draw_text_box`'s box."""
    gl = _glyphs(int(size))
    return gl.cw * max((len(s) for s in lines), default=0) + 2 * margin, \
        gl.lh * len(lines) + 2 * margin


def draw_text_box(frame: np.ndarray, lines: list[str], corner: str = "tl", size: int = 12,
                  colour=(255, 255, 255), shade: float = 0.45, margin: int = 4,
                  inset: int = 0) -> None:
    """Write ``lines`` in a darkened box into ``frame`` (in place) at a corner
    (``tl``, ``tr``, ``bl``, ``br``), ``inset`` more pixels from its top or bottom edge."""
    if not lines:
        return
    gl = _glyphs(int(size))
    h, w = frame.shape[:2]
    tw = gl.cw * max(len(s) for s in lines)
    bw, bh = min(w, tw + 2 * margin), min(h, gl.lh * len(lines) + 2 * margin)
    x0 = margin if corner[1] == "l" else max(0, w - bw - margin)
    y0 = margin + inset if corner[0] == "t" else max(0, h - bh - margin - inset)
    box = frame[y0:y0 + bh, x0:x0 + bw]
    k = int(round(shade * 256))
    box[:] = (box.astype(np.uint16) * k >> 8).astype(np.uint8)
    col = np.asarray(colour, np.uint16)
    for i, s in enumerate(lines):
        a = gl.mask(s)
        r0 = margin + i * gl.lh
        a = a[:max(0, bh - r0), :max(0, bw - margin)]
        if a.size == 0:
            continue
        region = box[r0:r0 + a.shape[0], margin:margin + a.shape[1]]
        a3 = a[:region.shape[0], :region.shape[1], None]      # clipped at the frame's edge
        region[:] = ((region.astype(np.uint16) * (255 - a3) + col * a3) // 255).astype(np.uint8)



#: the steering-wheel gauge: rim and spokes, the mark at the wheel's top (straight ahead)
WHEEL_GREY, WHEEL_MARK = (205, 205, 210), (235, 45, 30)
WHEEL_MARK_HALF = math.radians(12.0)     # half the mark's arc on the rim
WHEEL_SPOKES = (0.0, math.pi, 1.5 * math.pi)  # from +x of the image, anticlockwise: 3, 9, 6


def draw_steering_wheel(frame: np.ndarray, angle: float, centre, radius: float) -> None:
    """A steering wheel as the driver sees it, turned by ``angle`` [rad] (ISO 8855: positive
    turns left, anticlockwise on the image), into ``frame`` (in place) around ``centre``
    (column, row) with rim radius ``radius`` [px]: a darkened disc, a light rim and three
    spokes (at 3, 9 and 6 o'clock when straight), and a red mark on the rim at 12 o'clock
    when straight, so the angle reads at a glance -- the mark is at
    ``pi/2 + angle`` anticlockwise from the image's +x (column) axis."""
    h, w = frame.shape[:2]
    cx, cy = float(centre[0]), float(centre[1])
    lw = max(2.0, 0.16 * radius)                 # rim and spoke width [px]
    R = radius + lw
    c0, c1 = max(0, int(cx - R - 2)), min(w, int(cx + R + 3))
    r0, r1 = max(0, int(cy - R - 2)), min(h, int(cy + R + 3))
    if c1 <= c0 or r1 <= r0:
        return
    xx, yy = np.meshgrid(np.arange(c0, c1) + 0.5 - cx, cy - (np.arange(r0, r1) + 0.5))
    rr = np.hypot(xx, yy)
    patch = frame[r0:r1, c0:c1]
    disc = rr <= R + 1
    patch[disc] = (patch[disc].astype(np.uint16) * 115 >> 8).astype(np.uint8)
    rim = np.abs(rr - radius) <= 0.5 * lw
    ink = rim | (rr <= 0.22 * radius)
    for a in WHEEL_SPOKES:
        ux, uy = math.cos(a + angle), math.sin(a + angle)
        along = xx * ux + yy * uy
        ink |= (np.abs(-xx * uy + yy * ux) <= 0.4 * lw) & (along > 0) & (rr < radius)
    patch[ink] = WHEEL_GREY
    phi = np.arctan2(yy, xx)
    off = np.angle(np.exp(1j * (phi - (0.5 * math.pi + angle))))
    mark = (np.abs(rr - radius) <= 0.75 * lw) & (np.abs(off) <= WHEEL_MARK_HALF)
    patch[mark] = WHEEL_MARK


def _axis_label(d: display.Display, width: int = 16) -> str:
    return "\n".join(textwrap.wrap(d.label, width) + [f"[{display.pretty_unit(d.unit)}]"])


class PlotPanel:
    """Channel plots of one or more results over ``[t0, t1]`` with a moving time cursor.

    ``series`` is a list of (label, channels) where channels maps names to arrays (a
    Result's ``.channels``, plus any derived channel); ``channels`` are channel names or
    GROUPS keys, one axes each, as many as fit (``height // MIN_AXES_HEIGHT``). A channel missing from a later series (a model that has
    no such output) is left out of that series. ``draw(t, out)`` writes the panel for time
    ``t`` into ``out`` (``height`` x ``width`` x 3, uint8).
    """

    def __init__(self, series, t0: float, t1: float, width: int, height: int,
                 channels=PANEL_CHANNELS):
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        first = series[0][1]
        items = [it for it in channels if any(c in first for c in members(it))]
        if not items:
            raise ValueError(f"none of the panel channels ({', '.join(channels)}) is in the "
                             "result")
        items = items[:max(1, int(height) // MIN_AXES_HEIGHT)]     # as many as fit
        self.width, self.height = int(width), int(height)
        self.series, self.channels = series, items
        dpi = 100
        # constrained layout keeps every label in the picture; a panel too small for its
        # labels (a thumbnail) gets fixed margins instead
        roomy = width >= MIN_PANEL_WIDTH and height >= MIN_AXES_HEIGHT * len(items)
        fig = Figure(figsize=(width / dpi, height / dpi), dpi=dpi, facecolor="white",
                     layout="constrained" if roomy else None)
        FigureCanvasAgg(fig)
        fs = max(6.0, min(8.5, height / (14 * len(items)) + 2.5))
        axes = np.atleast_1d(fig.subplots(len(items), 1, sharex=True))
        self._curves = []          # per axes: [(scale, t, v, rgb)]
        for ax, item in zip(axes, items):
            chans = [c for c in members(item) if c in first]
            d = channel_display(chans[0])
            curves = []
            for j, (label, ch) in enumerate(series):
                for m, name in enumerate(chans):
                    if name not in ch:
                        continue
                    t = np.asarray(ch["time"], float)
                    v = np.asarray(ch[name], float)
                    sel = (t >= t0 - 1e-9) & (t <= t1 + 1e-9)
                    if len(chans) > 1:      # colour: the member; line style: the series
                        colour, style = MEMBER_COLOURS[m % 4], SERIES_STYLES[j % 4]
                        tag = name.rsplit("_", 1)[1].upper() if j == 0 else None
                    else:
                        colour = SERIES_COLOURS[j % len(SERIES_COLOURS)]
                        style, tag = SERIES_STYLES[j % 4], None
                    ax.plot(t[sel], d(v[sel]), style, lw=1.1, color=colour, label=tag)
                    curves.append((d.factor, t, v, tuple(int(colour[k:k + 2], 16)
                                                         for k in (1, 3, 5))))
            self._curves.append(curves)
            shown = d.with_label(d.label.rsplit(" ", 1)[0]) if len(chans) > 1 else d
            if roomy:      # the label as a title over the axes: reads across, never collides
                ax.set_title(shown.text(), fontsize=fs, loc="left", pad=2)
            else:
                ax.set_ylabel(_axis_label(shown), fontsize=fs)
            ax.tick_params(labelsize=fs * 0.9)
            ax.grid(True, lw=0.4, alpha=0.6)
            ax.set_xlim(t0, t1 if t1 > t0 else t0 + 1e-3)
            if len(chans) > 1:
                ax.legend(fontsize=fs * 0.8, loc="upper left", bbox_to_anchor=(1.0, 1.0),
                          frameon=False, handlelength=1.0, borderaxespad=0.2)
        if len(series) > 1:      # which series is which: colour in single plots, style in groups
            from matplotlib.lines import Line2D

            handles = [Line2D([], [], color=SERIES_COLOURS[j % len(SERIES_COLOURS)],
                              ls=SERIES_STYLES[j % 4], lw=1.2, label=lab)
                       for j, (lab, _) in enumerate(series)]
            fig.legend(handles=handles, loc="outside upper center", ncol=len(series),
                       fontsize=fs * 0.85, frameon=False, handlelength=1.6)
        axes[-1].set_xlabel("time [s]", fontsize=fs)
        if not roomy:
            fig.subplots_adjust(left=0.3, right=0.97, top=0.97,
                                bottom=0.07 + 0.2 / len(items), hspace=0.15)
        fig.canvas.draw()
        self.background = np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()
        self._axes = []
        for ax in axes:
            bb = ax.get_window_extent()
            (x_a, y_a), (x_b, y_b) = ax.transData.transform([(0.0, 0.0), (1.0, 1.0)])
            self._axes.append({
                "rows": (int(height - bb.y1) + 1, int(height - bb.y0) - 1),
                "cols": (int(bb.x0) + 1, int(bb.x1) - 1),
                "tx": (x_a, x_b - x_a),                       # col = a + b t
                "vy": (height - y_a, -(y_b - y_a)),           # row = a + b v
            })

    def draw(self, t: float, out: np.ndarray) -> np.ndarray:
        np.copyto(out, self.background)
        for a, curves in zip(self._axes, self._curves):
            r0, r1 = a["rows"]
            c0, c1 = a["cols"]
            col = min(max(int(round(a["tx"][0] + a["tx"][1] * t)), c0 + 2), c1 - 2)
            out[r0:r1, col - 1:col + 2] = (220, 30, 30)
            for k, tt, vv, rgb in curves:
                v = k * float(np.interp(t, tt, vv))
                row = int(round(a["vy"][0] + a["vy"][1] * v))
                if r0 + 2 <= row <= r1 - 3:
                    out[row - 2:row + 3, max(c0, col - 2):col + 3] = rgb
        return out

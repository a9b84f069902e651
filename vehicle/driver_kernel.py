"""The shipped drivers as compiled code: tables that the tyre kernel evaluates in the step.

Signs and units: vehicle.drivers (its objects are the reference; this module computes the very
same commands without Python in the loop).

A driver made only of the shipped pieces -- profiles (Constant, Step, Ramp, Sine,
SineWithDwell, Table, Scaled), Steering, PathFollower on a Polyline or a Circle,
SpeedPI, OpenLoopTorque, Release -- is encoded by :func:`encode` into one float table
(its parameters; paths and tables inline) and one float state row (its integrators, rate
limits, path hint). :func:`driver_command` evaluates it for one car exactly as
``Driver.command(t, obs)`` does: the same operations in the same order, so the commands agree
to the last bit with the object's. Anything else (a user's own driver class, or a subclass of
a shipped one) is not encodable: :func:`encode` returns None and the simulation calls the
Python object instead.

Profiles are encoded as linear combinations ``offset + sum_i gain_i leaf_i(t)`` of their leaves
(Scaled nests linearly), each leaf a row ``(kind, gain, a, b, c, d)``.

Table layout (offsets relative to the car's base ``b``)::

    b + 0   steering kind (ST_PROFILE, ST_PATH)      b + 1  its section's offset
    b + 2   longitudinal kind (LO_TORQUE, LO_SPEED)  b + 3  its section's offset
    b + 4   release time [s] (inf: none)              b + 5  release x [m] (inf: none)

State row (per car, NSTATE floats): see the S_* names; NaN stands for "None".
"""
from __future__ import annotations

import math

import numpy as np

from vehicle._jit import jit
from vehicle import drivers as D

# ---- kinds ----------------------------------------------------------------------------------
ST_PROFILE, ST_PATH = 0, 1
LO_TORQUE, LO_SPEED = 0, 1
LEAF_CONSTANT, LEAF_STEP, LEAF_RAMP, LEAF_SINE, LEAF_DWELL, LEAF_TABLE = range(6)
PATH_POLYLINE, PATH_CIRCLE = 0, 1
METHOD_PURE_PURSUIT, METHOD_STANLEY = 0, 1
NHEAD = 6
# ---- state row ------------------------------------------------------------------------------
(S_STEER_T, S_STEER_LAST, S_PI_T, S_PI_INT, S_RELEASED, S_PF_HINT, S_PF_INT, S_PF_T, S_PF_LAST,
 S_PF_ERROR) = range(10)
NSTATE = 10
# ---- path follower section ------------------------------------------------------------------
(PF_METHOD, PF_L, PF_B, PF_PREVIEW_TIME, PF_MIN_PREVIEW, PF_K_US, PF_STANLEY, PF_SOFT,
 PF_FF_PREVIEW, PF_INTEGRAL, PF_MAX_STEER, PF_RATE, PF_PATH_KIND, PF_PATH) = range(14)
NPF = 14


class _Writer:
    """Appends float rows to a growing table; returns their offsets."""

    def __init__(self):
        self.rows: list[float] = []

    def reserve(self, n: int) -> int:
        off = len(self.rows)
        self.rows.extend([0.0] * n)
        return off

    def put(self, values) -> int:
        off = len(self.rows)
        self.rows.extend(float(v) for v in values)
        return off


class NotEncodable(TypeError):
    """A driver part that only Python can evaluate."""


def _chain(profile) -> tuple[object, list[tuple[float, float]]]:
    """Peel Scaled wrappers: (inner profile, [(gain, offset), ...] innermost first)."""
    pairs = []
    while type(profile) is D.Scaled:
        pairs.append((profile.gain, profile.offset))
        profile = profile.profile
    return profile, pairs[::-1]


_LEAF_TYPES = (D.Constant, D.Step, D.Ramp, D.Sine, D.SineWithDwell, D.Table)


def _encode_term(w: _Writer, profile) -> int:
    """A leaf inside Scaled wrappers: [kind, a, b, c, d, n, g1, o1, ...]."""
    leaf, pairs = _chain(profile)
    t = type(leaf)
    if t not in _LEAF_TYPES:
        raise NotEncodable(f"profile {t.__name__}")
    if t is D.Constant:
        row = (LEAF_CONSTANT, leaf.value, 0, 0, 0)
    elif t is D.Step:
        row = (LEAF_STEP, leaf.value, leaf.t0, leaf.rate, 0)
    elif t is D.Ramp:
        row = (LEAF_RAMP, leaf.rate, leaf.t0, leaf.limit, 0)
    elif t is D.Sine:
        row = (LEAF_SINE, leaf.amplitude, leaf.frequency, leaf.t0, leaf.cycles)
    elif t is D.SineWithDwell:
        row = (LEAF_DWELL, leaf.amplitude, leaf.frequency, leaf.dwell, leaf.t0)
    else:
        xo = w.put(np.concatenate([leaf.times, leaf.values]))
        row = (LEAF_TABLE, xo, leaf.times.size, 0, 0)
    return w.put(list(row) + [len(pairs)] + [v for pr in pairs for v in pr])


def _encode_profile(w: _Writer, profile) -> int:
    """A profile: [n_terms, is_sum, n_outer, (g, o) * n_outer, term offsets...]: one term
    (a leaf inside Scaled wrappers; the layout keeps room for sums of terms). Evaluated with
    Python's own operations."""
    terms = [_encode_term(w, profile)]
    outer = []
    is_sum = 0.0
    return w.put([len(terms), is_sum, len(outer)] + [v for pr in outer for v in pr] + terms)


def _encode_path(w: _Writer, path) -> tuple[int, int]:
    if type(path) is D.Polyline:
        n = path.x.size
        return PATH_POLYLINE, w.put(np.concatenate(
            [[n], path.x, path.y, path.s, path.heading, path.curvature, path.seg_heading]))
    if type(path) is D.Circle:
        return PATH_CIRCLE, w.put([path.radius, path.cx, path.cy, path.direction, path.theta0])
    raise NotEncodable(f"path {type(path).__name__}")


def encode(driver, mass: float, radius: float) -> tuple[np.ndarray, np.ndarray] | None:
    """(table, state) of ``driver`` after ``driver.reset(mass, radius)``; None when only
    Python can evaluate it. The state row starts as the reset object's state."""
    try:
        return _encode(driver, mass, radius)
    except NotEncodable:
        return None


def _encode(driver, mass, radius):
    if type(driver) is not D.Driver:
        raise NotEncodable("driver")
    w = _Writer()
    head = w.reserve(NHEAD)
    st = np.full(NSTATE, np.nan)
    st[S_PI_INT] = st[S_PF_INT] = st[S_PF_LAST] = st[S_PF_ERROR] = 0.0
    st[S_RELEASED] = 0.0
    st[S_STEER_LAST] = 0.0
    s = driver.steering
    if type(s) is D.Steering:
        prof = _encode_profile(w, s.profile)
        sec = w.put([1.0 if s.at == "steering_wheel" else 0.0, s.ratio, s.rate_limit, prof])
        w.rows[head], w.rows[head + 1] = ST_PROFILE, sec
        st[S_STEER_LAST] = getattr(s, "_last", 0.0)
    elif type(s) is D.PathFollower:
        kind, poff = _encode_path(w, s.path)
        sec = w.put([METHOD_STANLEY if s.method == "stanley" else METHOD_PURE_PURSUIT,
                     s.wheelbase, s.cg_to_rear, s.preview_time, s.min_preview,
                     s.understeer_gradient, s.stanley_gain, s.soft_speed,
                     s.feedforward_preview, s.integral_gain, s.max_steer, s.rate_limit, kind,
                     poff])
        w.rows[head], w.rows[head + 1] = ST_PATH, sec
    else:
        raise NotEncodable("steering")
    lon = driver.longitudinal
    rel_t = rel_x = math.inf
    if type(lon) is D.Release:
        rel_t, rel_x = lon.time, lon.x
        lon = lon.inner
    if type(lon) is D.SpeedPI:
        sec = w.put([lon.kp, lon.ki, lon.brake_gain, mass * radius,
                     _encode_profile(w, lon.target)])
        w.rows[head + 2], w.rows[head + 3] = LO_SPEED, sec
    elif type(lon) is D.OpenLoopTorque:
        sec = w.put([_encode_profile(w, lon.drive), _encode_profile(w, lon.brake)])
        w.rows[head + 2], w.rows[head + 3] = LO_TORQUE, sec
    else:
        raise NotEncodable("longitudinal")
    w.rows[head + 4], w.rows[head + 5] = rel_t, rel_x
    return np.asarray(w.rows, dtype=float), st


# ------------------------------------------------------------------------------ kernels --
@jit
def _interp(x, tab, xo, yo, n):
    """np.interp(x, tab[xo:xo+n], tab[yo:yo+n]) with NumPy's own arithmetic."""
    if x < tab[xo]:
        return tab[yo]
    if x > tab[xo + n - 1]:
        return tab[yo + n - 1]
    lo = 0
    hi = n - 1
    while hi - lo > 1:  # tab[xo+lo] <= x < tab[xo+hi]
        mid = (lo + hi) // 2
        if tab[xo + mid] <= x:
            lo = mid
        else:
            hi = mid
    if x >= tab[xo + n - 1]:
        return tab[yo + n - 1]
    j = lo
    if tab[xo + j] == x:
        return tab[yo + j]
    slope = (tab[yo + j + 1] - tab[yo + j]) / (tab[xo + j + 1] - tab[xo + j])
    r = slope * (x - tab[xo + j]) + tab[yo + j]
    if r != r:
        r = slope * (x - tab[xo + j + 1]) + tab[yo + j + 1]
        if r != r and tab[yo + j] == tab[yo + j + 1]:
            r = tab[yo + j]
    return r


@jit
def _term(tab, r, t):
    """A leaf and its Scaled wrappers (see _encode_term)."""
    kind = int(tab[r])
    a = tab[r + 1]
    b = tab[r + 2]
    c = tab[r + 3]
    d = tab[r + 4]
    if kind == LEAF_CONSTANT:
        v = a
    elif kind == LEAF_STEP:  # value a, t0 b, rate c
        if t <= b:
            v = 0.0
        elif math.isinf(c):
            v = a
        else:
            v = math.copysign(min(abs(a), c * (t - b)), a)
    elif kind == LEAF_RAMP:  # rate a, t0 b, limit c
        v = a * max(0.0, t - b)
        v = math.copysign(min(abs(v), c), v) if v != 0.0 else 0.0
    elif kind == LEAF_SINE:  # amplitude a, frequency b, t0 c, cycles d
        u = t - c
        if u <= 0 or u >= d / b:
            v = 0.0
        else:
            v = a * math.sin(2 * math.pi * b * u)
    elif kind == LEAF_DWELL:  # amplitude a, frequency b, dwell c, t0 d
        u = t - d
        T = 1.0 / b
        w = 2 * math.pi * b
        if u <= 0:
            v = 0.0
        elif u < 0.75 * T:
            v = a * math.sin(w * u)
        elif u < 0.75 * T + c:
            v = -a
        elif u - c < T:
            v = a * math.sin(w * (u - c))
        else:
            v = 0.0
    else:
        n = int(b)
        xo = int(a)
        v = _interp(t, tab, xo, xo + n, n)
    for k in range(int(tab[r + 5])):
        v = tab[r + 6 + 2 * k] * v + tab[r + 7 + 2 * k]
    return v


@jit
def profile_value(tab, p, t):
    """The profile encoded at ``tab[p:]`` at time ``t`` (see _encode_profile)."""
    n = int(tab[p])
    nout = int(tab[p + 2])
    to = p + 3 + 2 * nout
    if tab[p + 1] > 0.5:
        v = 0.0
        for k in range(n):
            v = v + _term(tab, int(tab[to + k]), t)
    else:
        v = _term(tab, int(tab[to]), t)
    for k in range(nout):
        v = tab[p + 3 + 2 * k] * v + tab[p + 4 + 2 * k]
    return v


@jit
def _wrap(angle):
    return math.atan2(math.sin(angle), math.cos(angle))


@jit
def _poly_point(tab, po, s):
    n = int(tab[po])
    xo = po + 1
    yo = xo + n
    so = yo + n
    ho = so + n
    ko = ho + n
    length = tab[so + n - 1]
    if s <= 0.0 or s >= length:
        if s <= 0.0:
            i = 0
            s_end = 0.0
        else:
            i = n - 1
            s_end = length
        h = tab[ho + i]
        d = s - s_end
        return tab[xo + i] + d * math.cos(h), tab[yo + i] + d * math.sin(h), h, 0.0
    return (_interp(s, tab, so, xo, n), _interp(s, tab, so, yo, n), _interp(s, tab, so, ho, n),
            _interp(s, tab, so, ko, n))


@jit
def _poly_project(tab, po, x, y, hint):
    """Polyline.project with the same search window and ties."""
    npts = int(tab[po])
    xo = po + 1
    yo = xo + npts
    so = yo + npts
    sho = po + 1 + 5 * npts        # seg_heading
    n = npts - 1
    if hint != hint:
        lo = 0
        hi = n
    else:
        # searchsorted(s, hint) (side left): first index with s >= hint
        a = 0
        b = npts
        while a < b:
            m = (a + b) // 2
            if tab[so + m] < hint:
                a = m + 1
            else:
                b = m
        k = a - 1
        k = 0 if k < 0 else (n - 1 if k > n - 1 else k)
        lo = max(0, k - 20)
        hi = min(n, k + 200)
    best = math.inf
    j = 0
    uj = 0.0
    for q in range(lo, hi):
        x0 = tab[xo + q]
        y0 = tab[yo + q]
        dx = tab[xo + q + 1] - x0
        dy = tab[yo + q + 1] - y0
        L2 = dx * dx + dy * dy
        u = ((x - x0) * dx + (y - y0) * dy) / L2
        u = 0.0 if u < 0.0 else (1.0 if u > 1.0 else u)
        ex = x0 + u * dx - x
        ey = y0 + u * dy - y
        d2 = ex * ex + ey * ey
        if d2 < best:
            best = d2
            j = q - lo
            uj = u
    i = lo + j
    if i == 0 or i == n - 1:
        hseg = tab[sho + i]
        along = (x - tab[xo + i]) * math.cos(hseg) + (y - tab[yo + i]) * math.sin(hseg)
        seglen = tab[so + i + 1] - tab[so + i]
        if (i == 0 and along < 0) or (i == n - 1 and along > seglen):
            uj = along / seglen
    s = tab[so + i] + uj * (tab[so + i + 1] - tab[so + i])
    hseg = tab[sho + i]
    px = tab[xo + i] + uj * (tab[xo + i + 1] - tab[xo + i])
    py = tab[yo + i] + uj * (tab[yo + i + 1] - tab[yo + i])
    e = -(x - px) * math.sin(hseg) + (y - py) * math.cos(hseg)
    _, _, h, k = _poly_point(tab, po, s)
    return s, e, h, k


@jit
def _circle_point(tab, co, s):
    R = tab[co]
    d = tab[co + 3]
    th = tab[co + 4] + d * s / R
    return (tab[co + 1] + R * math.cos(th), tab[co + 2] + R * math.sin(th),
            th + d * math.pi / 2, d / R)


@jit
def _circle_project(tab, co, x, y, hint):
    R = tab[co]
    d = tab[co + 3]
    th = math.atan2(y - tab[co + 2], x - tab[co + 1])
    s = d * R * (th - tab[co + 4])
    if hint == hint:
        lap = 2 * math.pi * R
        s += lap * round((hint - s) / lap)
    dist = math.hypot(x - tab[co + 1], y - tab[co + 2])
    _, _, h, k = _circle_point(tab, co, s)
    return s, d * (R - dist), h, k


@jit
def _path_point(tab, kind, po, s):
    if kind == PATH_CIRCLE:
        return _circle_point(tab, po, s)
    return _poly_point(tab, po, s)


@jit
def _path_project(tab, kind, po, x, y, hint):
    if kind == PATH_CIRCLE:
        return _circle_project(tab, po, x, y, hint)
    return _poly_project(tab, po, x, y, hint)


@jit
def _follow(tab, f, st, so, t, ot, ox, oy, oyaw, ovx, ovy, orate):
    """PathFollower.steer."""
    dt = max(t - ot, 0.0)
    yaw = oyaw + orate * dt
    c = math.cos(oyaw)
    s_ = math.sin(oyaw)
    x = ox + (c * ovx - s_ * ovy) * dt
    y = oy + (s_ * ovx + c * ovy) * dt
    v = max(ovx, 0.0)
    vy = ovy
    r = orate
    ch = math.cos(yaw)
    sh = math.sin(yaw)
    L = tab[f + PF_L]
    kus = tab[f + PF_K_US]
    kind = int(tab[f + PF_PATH_KIND])
    po = int(tab[f + PF_PATH])
    hint = st[so + S_PF_HINT]
    if int(tab[f + PF_METHOD]) == METHOD_PURE_PURSUIT:
        b = tab[f + PF_B]
        px = x - b * ch
        py = y - b * sh
        s, e, _, _ = _path_project(tab, kind, po, px, py, hint)
        D_ = max(tab[f + PF_MIN_PREVIEW], tab[f + PF_PREVIEW_TIME] * v)
        tx, ty, _, _ = _path_point(tab, kind, po, s + D_)
        dist = math.hypot(tx - px, ty - py)
        course = yaw + (math.atan2(vy - b * r, v) if v > 1.0 else 0.0)
        eta = _wrap(math.atan2(ty - py, tx - px) - course)
        k = 2.0 * math.sin(eta) / max(dist, 1e-6)
        delta = math.atan(L * k) + kus * v * v * k
    else:
        a = L - tab[f + PF_B]
        px = x + a * ch
        py = y + a * sh
        s, e, h, k = _path_project(tab, kind, po, px, py, hint)
        if tab[f + PF_FF_PREVIEW] > 0:
            k = _path_point(tab, kind, po, s + tab[f + PF_FF_PREVIEW] * v)[3]
        course = yaw + (math.atan2(vy + a * r, v) if v > 1.0 else 0.0)
        delta = (_wrap(h - course) + math.atan2(-tab[f + PF_STANLEY] * e, tab[f + PF_SOFT] + v)
                 + (math.atan(L * k) + kus * v * v * k))
    st[so + S_PF_HINT] = s
    st[so + S_PF_ERROR] = e
    tprev = st[so + S_PF_T]
    if tprev == tprev:
        st[so + S_PF_INT] += e * (t - tprev)
    delta -= tab[f + PF_INTEGRAL] * st[so + S_PF_INT]
    ms = tab[f + PF_MAX_STEER]
    delta = min(max(delta, -ms), ms)
    rate = tab[f + PF_RATE]
    if tprev == tprev and not math.isinf(rate):
        step = rate * (t - tprev)
        last = st[so + S_PF_LAST]
        delta = min(max(delta, last - step), last + step)
    st[so + S_PF_T] = t
    st[so + S_PF_LAST] = delta
    return delta


@jit
def driver_command(tab, st, t, ot, ox, oy, oyaw, ovx, ovy, orate, oload):
    """``Driver.command(t, obs)`` of the driver encoded in ``tab`` (its own table, offsets
    local to it) with state row ``st``; ``obs`` = (t, x, y, yaw, vx, vy, yaw_rate,
    road_load_torque) of the observation. Returns (steer [rad, road wheels], drive [N m],
    brake [N m])."""
    b = 0
    so = 0
    if int(tab[b]) == ST_PROFILE:
        sec = int(tab[b + 1])
        v = profile_value(tab, int(tab[sec + 3]), t)
        if tab[sec] > 0.5:
            v /= tab[sec + 1]
        rate = tab[sec + 2]
        lt = st[so + S_STEER_T]
        if lt == lt and not math.isinf(rate):
            dt = max(t - lt, 0.0)
            last = st[so + S_STEER_LAST]
            v = min(max(v, last - rate * dt), last + rate * dt)
        st[so + S_STEER_T] = t
        st[so + S_STEER_LAST] = v
        steer = v
    else:
        steer = _follow(tab, int(tab[b + 1]), st, so, t, ot, ox, oy, oyaw, ovx, ovy, orate)
    if st[so + S_RELEASED] < 0.5 and (t >= tab[b + 4] or ox >= tab[b + 5]):
        st[so + S_RELEASED] = 1.0
    if st[so + S_RELEASED] > 0.5:
        return steer, 0.0, 0.0
    lo = int(tab[b + 3])
    if int(tab[b + 2]) == LO_SPEED:
        tp = st[so + S_PI_T]
        if tp != tp and tab[lo + 1] > 0:  # SpeedPI.control: start holding the road load
            st[so + S_PI_INT] = oload / (tab[lo + 3] * tab[lo + 1])
        e = profile_value(tab, int(tab[lo + 4]), t) - ovx
        if tp == tp:
            st[so + S_PI_INT] += e * (t - tp)
        st[so + S_PI_T] = t
        u = tab[lo + 3] * (tab[lo] * e + tab[lo + 1] * st[so + S_PI_INT])
        if u >= 0:
            return steer, u, 0.0
        return steer, 0.0, -u * tab[lo + 2]
    drive = profile_value(tab, int(tab[lo]), t)
    brake = max(0.0, profile_value(tab, int(tab[lo + 1]), t))
    return steer, drive, brake

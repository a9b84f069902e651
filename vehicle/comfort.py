"""Whole-body vibration for ride comfort, ISO 2631-1:1997: the frequency weightings Wk
(vertical, seated) and Wd (horizontal), the weighted r.m.s. acceleration a_w, the crest
factor, the maximum transient vibration value MTVV and the vibration dose value VDV; and
the acceleration of a point fixed to the car body (the driver's seat) from the recorded
MuJoCo states of a :class:`vehicle.results.Result`.

Weightings (ISO 2631-1:1997 Annex A)
-----------------------------------------------
Each weighting is the product of four analogue transfer functions of ``p = j 2 pi f``:

    band-limiting high-pass   H_h = 1 / (1 + sqrt(2) w1 / p + (w1 / p)^2)
    band-limiting low-pass    H_l = 1 / (1 + sqrt(2) p / w2 + (p / w2)^2)
    a-v transition            H_t = (1 + p / w3) / (1 + p / (Q4 w4) + (p / w4)^2)
    upward step               H_s = (1 + p / (Q5 w5) + (p / w5)^2)
                                    / (1 + p / (Q6 w6) + (p / w6)^2) * (w5 / w6)^2

    (w_i = 2 pi f_i)   f1     f2     f3     f4     Q4     f5     Q5     f6     Q6
    Wk                 0.4    100    12.5   12.5   0.63   2.37   0.91   3.35   0.91
    Wd                 0.4    100    2.0    2.0    0.63   (no upward step)

Note f6 = 3.35 Hz for Wk: with f5 = f6 the upward step would be the identity.

Discretisation: :func:`weight` filters in the time domain with the bilinear (Tustin)
transform of each second-order section, *prewarped*: every characteristic frequency f_i is
replaced by ``fs / pi * tan(pi f_i / fs)`` before the transform, so that each section's
corner (pole/zero) frequency is mapped exactly; the sections are cascaded as second-order
sections. The band-limiting low-pass at f2 = 100 Hz needs fs > 200 Hz (the study records
at 2 ms, fs = 500 Hz); at fs <= 200 Hz (e.g. the simulator's default 5 ms output) that one
section is left out - its gain is above 0.99 below 37 Hz, where a car body's motion lies.
``method="fft"`` instead multiplies the spectrum of the record, zero-padded to at least twice
its length so that nothing wraps round, by the exact analogue response (:func:`response`):
no frequency warping, same gain and phase as the analogue filter, but it sees the whole
record at once. Both are tested against ISO 2631-1 Table 3 and against each other.

Signs: vehicle.conventions (ISO 8855 body axes, z up). Units: m/s^2, s, Hz.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import signal

from vehicle.conventions import GRAVITY

#: ISO 2631-1:1997 Annex A parameters (Hz, -). ``None``: section absent.
PARAMETERS = {
    "k": dict(f1=0.4, f2=100.0, f3=12.5, f4=12.5, Q4=0.63, f5=2.37, Q5=0.91, f6=3.35, Q6=0.91),
    "d": dict(f1=0.4, f2=100.0, f3=2.0, f4=2.0, Q4=0.63, f5=None, Q5=None, f6=None, Q6=None),
}


def _params(kind: str) -> dict:
    try:
        return PARAMETERS[kind.lower().lstrip("w")]
    except KeyError:
        raise ValueError(f"weighting {kind!r}: valid are 'Wk' and 'Wd'") from None


def _sections(kind: str, warp=None, low_pass: bool = True) -> list[tuple[list, list]]:
    """Analogue sections (num, den) as polynomials in s, highest power first.

    ``warp(f)`` maps each characteristic frequency (prewarping); identity if None.
    """
    P = _params(kind)
    w = (lambda f: 2 * math.pi * (warp(f) if warp else f))
    w1, w2, w3, w4 = w(P["f1"]), w(P["f2"]), w(P["f3"]), w(P["f4"])
    secs = [([1.0, 0.0, 0.0], [1.0, math.sqrt(2) * w1, w1 * w1])]         # high-pass
    if low_pass:
        secs.append(([w2 * w2], [1.0, math.sqrt(2) * w2, w2 * w2]))         # low-pass
    # a-v transition: (1 + s/w3) / (1 + s/(Q4 w4) + s^2/w4^2)
    secs.append(([w4 * w4 / w3, w4 * w4], [1.0, w4 / P["Q4"], w4 * w4]))
    if P["f5"] is not None:
        w5, w6 = w(P["f5"]), w(P["f6"])
        # (1 + s/(Q5 w5) + s^2/w5^2) / (1 + s/(Q6 w6) + s^2/w6^2) * (w5/w6)^2
        secs.append(([1.0, w5 / P["Q5"], w5 * w5], [1.0, w6 / P["Q6"], w6 * w6]))
    return secs


def response(f, kind: str = "Wk") -> np.ndarray:
    """Complex gain of the analogue weighting at frequencies ``f`` [Hz] (|W| is Table 3)."""
    f = np.asarray(f, dtype=float)
    p = 2j * math.pi * f
    h = np.ones_like(p)
    for num, den in _sections(kind):
        h = h * np.polyval(num, p) / np.polyval(den, p)
    return h


def digital_sos(kind: str, fs: float) -> np.ndarray:
    """Second-order sections of the prewarped bilinear discretisation at ``fs`` [Hz]."""
    if fs <= 2 * 0.4 * 4:
        raise ValueError(f"fs = {fs} Hz is far too low for ISO 2631 weighting")
    low_pass = fs > 2 * _params(kind)["f2"] * 1.0001

    def warp(f):
        return fs / math.pi * math.tan(math.pi * f / fs)

    sos = []
    for num, den in _sections(kind, warp, low_pass):
        b, a = signal.bilinear(num, den, fs)
        b = np.concatenate([np.zeros(3 - len(b)), b])
        a = np.concatenate([np.zeros(3 - len(a)), a])
        sos.append(np.concatenate([b / a[0], a / a[0]]))
    return np.array(sos)


def weight(a, fs: float, kind: str = "Wk", method: str = "bilinear") -> np.ndarray:
    """The frequency-weighted acceleration a_w(t) of samples ``a`` at rate ``fs`` [Hz].

    ``method="bilinear"``: causal IIR filter (prewarped Tustin, see the module docstring),
    starting from rest. ``method="fft"``: the exact analogue gain and phase applied to the
    spectrum of the signal zero-padded to at least twice its length (circular otherwise).
    """
    a = np.asarray(a, dtype=float)
    if method == "bilinear":
        return signal.sosfilt(digital_sos(kind, fs), a)
    if method == "fft":
        n = a.size
        nfft = 1 << int(math.ceil(math.log2(max(2 * n, 2))))
        spec = np.fft.rfft(a, nfft)
        f = np.fft.rfftfreq(nfft, 1.0 / fs)
        return np.fft.irfft(spec * response(f, kind), nfft)[:n]
    raise ValueError(f"method {method!r}: 'bilinear' or 'fft'")


def rms(x) -> float:
    x = np.asarray(x, dtype=float)
    return float(np.sqrt(np.mean(x * x))) if x.size else 0.0


def vdv(aw, fs: float) -> float:
    """Vibration dose value (integral a_w^4 dt)^(1/4) [m/s^1.75] (rectangle rule)."""
    aw = np.asarray(aw, dtype=float)
    return float((np.sum(aw ** 4) / fs) ** 0.25)


def running_rms(aw, fs: float, tau: float = 1.0) -> np.ndarray:
    """The running r.m.s. of ``aw`` with linear integration over the last ``tau`` seconds
    (ISO 2631-1 6.3.1; before ``tau`` has passed, the missing samples count as zero)
    [same unit as aw], one value per sample."""
    aw = np.asarray(aw, dtype=float)
    if aw.size == 0:
        return 0.0          # as rms() and the peak of an empty window
    n = max(1, int(round(tau * fs)))
    c = np.concatenate([[0.0], np.cumsum(aw * aw)])
    k = np.arange(1, aw.size + 1)
    lo = np.maximum(k - n, 0)
    return np.sqrt(np.maximum(c[k] - c[lo], 0.0) / n)


def mtvv(aw, fs: float, tau: float = 1.0) -> float:
    """Maximum transient vibration value: the peak of the running r.m.s. with linear
    integration over ``tau`` seconds (ISO 2631-1 6.3.1, tau = 1 s) [m/s^2]."""
    return float(np.max(running_rms(aw, fs, tau)))


@dataclass(frozen=True)
class Exposure:
    """Weighted values of one signal over its window."""

    a_w: float            # weighted r.m.s. [m/s^2]
    peak: float           # max |a_w(t)| [m/s^2]
    crest_factor: float   # peak / a_w [1]
    vdv: float            # vibration dose value [m/s^1.75]
    mtvv: float           # maximum transient vibration value (1 s) [m/s^2]
    duration: float       # s

    def as_dict(self) -> dict:
        return dict(self.__dict__)


def evaluate(a, fs: float, kind: str = "Wk", window: slice | None = None,
             method: str = "bilinear") -> Exposure:
    """Weight the whole record ``a`` (so the filter has settled), then evaluate over
    ``window`` (a slice of samples; all of them if None)."""
    aw = weight(a, fs, kind, method)
    if window is not None:
        aw = aw[window]
    r = rms(aw)
    pk = float(np.max(np.abs(aw))) if aw.size else 0.0
    return Exposure(a_w=r, peak=pk, crest_factor=pk / r if r > 0 else math.nan,
                    vdv=vdv(aw, fs), mtvv=mtvv(aw, fs), duration=aw.size / fs)


# ----------------------------------------------------------------------- seat acceleration --
@dataclass(frozen=True)
class SeatPoint:
    """A point fixed to the car body, in body axes from the sprung CG [m].

    Default: the driver's hip (H-) point of the left-hand-drive sedan, 1.30 m behind the
    front axle (``x = a - 1.30``), 0.37 m left of the centre line, 0.10 m below the sprung
    CG (about 0.51 m above the ground for the sedan's 0.614 m CG height). ``x`` is given
    relative to the front axle so that the point follows the car's geometry.
    """

    behind_front_axle: float = 1.30
    y: float = 0.37
    z: float = -0.10

    def body_offset(self, params) -> np.ndarray:
        return np.array([params.a - self.behind_front_axle, self.y, self.z])


def quat_to_mat(q: np.ndarray) -> np.ndarray:
    """Rotation matrices (n, 3, 3) of unit quaternions (n, 4) in MuJoCo's (w, x, y, z); one
    quaternion (4,) gives one matrix (3, 3)."""
    w, x, y, z = np.asarray(q, dtype=float).T
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
    ], -2)


def point_kinematics(t, pos, quat, linvel, angvel_body, r_body) -> dict:
    """Velocity and acceleration of a body-fixed point from a free body's sampled state.

    ``pos`` (n, 3) origin position and ``linvel`` (n, 3) its velocity, world axes; ``quat``
    (n, 4) orientation; ``angvel_body`` (n, 3) angular velocity in body axes (MuJoCo's free
    joint qvel layout); ``r_body`` (3,) the point in body axes.

    Method: the point's velocity is exact at every sample, v_p = v_o + R (omega x r); its
    acceleration is the time derivative of that velocity by second-order central differences
    (one-sided at the ends, ``numpy.gradient``). One numerical differentiation of exact
    velocities instead of two of positions: the gain error of the central difference is
    sin(w dt)/(w dt), -0.7 % at 16 Hz and -2.6 % at 32 Hz for dt = 2 ms, where Wk is
    already down to 0.77 and 0.40. (MuJoCo's qacc is not recorded; replaying mj_forward
    would need the tyre pipeline's internal state at each sample.)

    Returns world-axes ``vel``, ``acc`` (n, 3) and ``acc_body`` (n, 3): the reading of a
    body-fixed accelerometer at the point, R^T (a_p - g), g = (0, 0, -9.81) - so its z
    is about +9.81 at rest and a tilted body reads g sin(tilt) laterally.
    """
    t = np.asarray(t, dtype=float)
    R = quat_to_mat(quat)
    r = np.asarray(r_body, dtype=float)
    w_world = np.einsum("nij,nj->ni", R, np.asarray(angvel_body, dtype=float))
    arm = np.einsum("nij,j->ni", R, r)
    vel = np.asarray(linvel, dtype=float) + np.cross(w_world, arm)
    acc = np.gradient(vel, t, axis=0, edge_order=2)
    specific = acc + np.array([0.0, 0.0, GRAVITY])
    acc_body = np.einsum("nji,nj->ni", R, specific)
    return {"pos": np.asarray(pos, dtype=float) + arm, "vel": vel, "acc": acc,
            "acc_body": acc_body}


def seat_acceleration(result, sim, car: int = 0, point: SeatPoint | None = None) -> dict:
    """Seat-point kinematics of car ``car`` of the Simulation ``sim`` that produced
    ``result`` (which must hold its recorded states, ``record_states=True``).

    Returns :func:`point_kinematics`' dict plus ``time``, ``az`` (world vertical
    acceleration, the Wk input), ``ay_body`` (lateral accelerometer reading incl. the
    gravity component of roll, the Wd input), ``fs`` and ``r_body``.
    """
    point = point or SeatPoint()
    st = result.states
    if not st:
        raise ValueError("the result holds no recorded states (run with record_states=True)")
    ci = sim.car_index[car]
    m = sim.model
    q0, v0 = ci.free_qpos, ci.free_dof
    # the chassis frame in the root (free-joint) frame: identity for vehicle.build's cars,
    # composed here in case it is not
    r_chassis = point.body_offset(ci.params)
    if ci.chassis != ci.root:
        Rc = quat_to_mat(m.body_quat[ci.chassis][None])[0]
        r_chassis = m.body_pos[ci.chassis] + Rc @ r_chassis
    qpos, qvel = st["qpos"], st["qvel"]
    kin = point_kinematics(st["time"], qpos[:, q0:q0 + 3], qpos[:, q0 + 3:q0 + 7],
                           qvel[:, v0:v0 + 3], qvel[:, v0 + 3:v0 + 6], r_chassis)
    dt = float(np.median(np.diff(st["time"])))
    kin.update(time=np.asarray(st["time"]), az=kin["acc"][:, 2], ay_body=kin["acc_body"][:, 1],
               fs=1.0 / dt, r_body=r_chassis)
    return kin

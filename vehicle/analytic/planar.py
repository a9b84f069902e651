"""The planar four-wheel handling model: the "Simulink" side of the Simulink-vs-ADAMS
cross-check (Blundell & Harty, ch. 6, eq. 6.28-6.38; docs/blundell_harty_ch6.md), driven by
the project's own tyre objects, vectorised over cases, with options for what the multibody
car adds (a roll degree of freedom, tyres in series, tyre relaxation). Equations,
assumptions, each option and the range of validity: docs/planar_model.md. Speed:
bench/bench_planar.py.

Frame, signs and the one source of the equations: vehicle.analytic.planar_equations.

Outputs (:class:`PlanarResult`): channels named as vehicle.results - ``time``, ``x``, ``y``,
``yaw``, ``vx``, ``vy``, ``speed``, ``ax``, ``ay``, ``yaw_rate``, ``side_slip``, ``steer``,
``fx_required``, ``roll``, ``roll_rate``, ``side_slip_cg`` (the total CG's, which moves
sideways as the body rolls) and per corner ``steer_c, alpha_c, kappa_c, fz_c,
fx_c, fy_c, mz_c, omega_c, drive_torque_c, brake_torque_c``; shape (n_cases, n_out),
``time`` (n_out,).
"""
from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass, field

import numpy as np

from vehicle.formulas import effective_rolling_radius
from vehicle._jit import ENABLED as _JIT_ENABLED
from vehicle.analytic.bicycle import total_yaw_inertia
from vehicle.analytic.planar_equations import (
    K_ACK, K_C, K_COMP, K_D, K_DP, K_DT, K_E, K_HTF, K_IZ, K_J, K_KS, K_KT, K_M, K_MU, K_NS,
    K_PMAX, K_RELAX, K_RM, K_ROLL, K_SMAX, K_TMAX, K_TR, K_TR1, K_VLOW, K_WB, MODE_DISTRIBUTED,
    MODE_FREE, MODE_IMPLIED, NCH, NK, NS, NSC, NWC, ROLL_RIGID, ROLL_SERIES_STATE,
    ROLL_SERIES_STATIC, SCALARS, S_OM, S_UX, S_VX,
    WHEEL_QUANTITIES, W_AXLE, W_BSPLIT, W_CALPHA, W_CAX, W_CAY, W_CKAPPA, W_CX, W_CY, W_DSPLIT,
    W_FZ0, W_IW, W_KFY, W_KMZ, W_KZ, W_R0, W_SIDX, W_SIGA, W_SIGK, W_X, W_Y, tyre_forces,
    tyre_relaxation, _integrate, _integrate_python)
from vehicle.contact import carcass_damping
from vehicle.conventions import CORNER_AXLE, CORNER_SIDE, CORNERS, GRAVITY
from vehicle.derived import (UPRIGHT_INERTIA, WHEEL_TRANSVERSE_INERTIA, Derived, derive,
                             drive_split)
from vehicle.params import VehicleParams
from vehicle.results import channel
from vehicle.tyres import make_tyre
from vehicle.tyres.base import Tyre
from vehicle.tyres.dispatch import TYRE_PYTHON, tyre_model_id


# ---- Python-side model ------------------------------------------------------------------
def _kernel_id(tyre) -> int | None:
    """The compiled-path id of a shipped tyre, or None (then the Python-tyre path)."""
    if not _JIT_ENABLED or type(tyre).forces is not Tyre.forces:
        return None
    mid = tyre_model_id(tyre)   # the contact kernel's own (vehicle.tyres.dispatch)
    return None if mid == TYRE_PYTHON else mid


#: Named sets of options (docs/planar_model.md): "seed" is the seed study's own model (no
#: roll, quasi-static geometric transfer 6.35/6.36, steady-state tyre); "roll_stiffness"
#: splits the transfer by the suspension roll stiffnesses (Milliken), still quasi-static;
#: "dynamic" has what the MuJoCo car has: a roll degree of freedom on the suspension's roll
#: stiffness and damping with the tyres in series, the unsprung masses rolling with the body
#: (the equivalent suspension's slides), and -- when the car's tyre is transient
#: (``tyre.transient``) -- tyre relaxation with carcass damping.
CONFIGURATIONS = {
    "seed": {"load_transfer": "geometric"},
    "roll_stiffness": {"load_transfer": "roll_stiffness"},
    "dynamic": {"load_transfer": "roll_stiffness", "roll_stiffness": "with_tyres",
                "unsprung_path": "body", "roll_dof": True, "relaxation": "car"},
}


def _choice(name, value, options):
    if value not in options:
        raise ValueError(f"{name} = {value!r}: use " + " or ".join(repr(o) for o in options))
    return value


class PlanarModel:
    """One car as a planar four-wheel model (module docstring; docs/planar_model.md).

    Parameters
    ----------
    params : VehicleParams
    tyre : Tyre, optional
        The tyre object (default the car's own, vehicle.tyres.make_tyre).
    load_transfer : "roll_stiffness" (default) or "geometric" (the seed's 6.35/6.36)
        Lateral load-transfer law.
    roll_stiffness : "suspension" (springs + bars, default) or "with_tyres"
        The roll stiffnesses that carry the sprung moment: the suspension's alone, or in
        series with the tyres' vertical stiffness (k_t t^2 / 2 per axle).
    roll_shift : bool
        Quasi-static laws: add the rolled CG's lateral shift (gravity) to the moment.
    unsprung_path : "axle" (default) or "body"
        Where the unsprung masses' lateral inertia moment goes: straight to their own axle's
        tyres (a suspension whose links carry it, Milliken), or through the body and the
        springs with the unsprung masses rolling with the body (the MuJoCo car's equivalent
        suspension: uprights on slides fixed to the body). Roll centres must be 0 for "body".
    roll_dof : bool
        A roll degree of freedom: the sprung mass rolls about the roll axis on the
        suspension's roll stiffness and damping (tyres in series as massless axle-roll
        states with ``roll_stiffness="with_tyres"``); the load transfer follows the
        suspension moments instead of ay; gravity and the wheels' gyroscopic moments act.
    relaxation : bool or "car"
        Tyre relaxation: each wheel's slips follow first-order deflection states with the
        tyre's relaxation lengths, plus carcass damping, as vehicle.contact's transient tyre
        ("car": as the car's ``tyre.transient``).
    carcass_damping_ratio : float, optional
        With ``relaxation``: the damping ratio of the deflection springs (default the car's
        ``tyre.carcass_damping_ratio``; 0 for none).
    roll_centres : (front, rear) roll-centre heights [m]
        Milliken's geometric transfer term; (0, 0) is the equivalent suspension's ground-level
        roll axis (vehicle.derived).
    compliance_steer : ((k_fy, k_mz) front, (k_fy, k_mz) rear)
        Per-axle compliance steer [rad/N], [rad/(N m)] of each wheel's own Fy and Mz.
    derived : Derived, optional
        ``derive(params, tyre)`` if already computed.
    """

    def __init__(self, params: VehicleParams, tyre=None, *, load_transfer="roll_stiffness",
                 roll_stiffness="suspension", roll_shift=False, unsprung_path="axle",
                 roll_dof=False, relaxation=False, carcass_damping_ratio=None,
                 derived: Derived | None = None,
                 roll_centres: tuple[float, float] = (0.0, 0.0),
                 compliance_steer: tuple = ((0.0, 0.0), (0.0, 0.0))):
        self.load_transfer = _choice("load_transfer", load_transfer,
                                     ("roll_stiffness", "geometric"))
        self.roll_stiffness = _choice("roll_stiffness", roll_stiffness,
                                      ("suspension", "with_tyres"))
        self.unsprung_path = _choice("unsprung_path", unsprung_path, ("axle", "body"))
        self.roll_shift = bool(roll_shift)
        self.roll_dof = bool(roll_dof)
        if relaxation == "car":
            relaxation = params["tyre.transient"]
        elif not isinstance(relaxation, (bool, np.bool_)):
            raise ValueError(f"relaxation = {relaxation!r}: use True, False or 'car' (the "
                             "car's tyre.transient)")
        self.relaxation = bool(relaxation)
        self.params = params
        self.tyre = make_tyre(params) if tyre is None else tyre
        self.derived = derive(params, self.tyre) if derived is None else derived
        # roll-centre heights [m] front, rear (0, 0: the equivalent suspension's roll axis
        # on the ground); others, e.g. a linkage's from the K&C rig, give Milliken's
        # geometric term and shorten the sprung CG's lever h' to the roll axis
        self.roll_centres = (float(roll_centres[0]), float(roll_centres[1]))
        # compliance steer per axle (front, rear): (k_fy [rad/N], k_mz [rad/(N m)]), each
        # wheel steering (ISO, + left) by k_fy Fy + k_mz Mz of its own forces in ISO-W (the
        # same coefficients on both sides: the mirror image flips Fy, Mz and the steer)
        self.compliance_steer = tuple((float(a), float(b)) for a, b in compliance_steer)
        if self.load_transfer == "geometric" and (
                self.roll_dof or self.unsprung_path != "axle" or self.roll_stiffness !=
                "suspension" or self.roll_shift):
            raise ValueError("load_transfer = 'geometric' splits the transfer by the axle "
                             "load shares alone: roll_dof, unsprung_path, roll_stiffness and "
                             "roll_shift need load_transfer = 'roll_stiffness'")
        if self.roll_dof and self.roll_shift:
            raise ValueError("roll_shift is the quasi-static form of the roll degree of "
                             "freedom's gravity term: with roll_dof = True leave it False")
        if self.unsprung_path == "body" and self.roll_centres != (0.0, 0.0):
            raise ValueError(f"unsprung_path = 'body' is the equivalent suspension, whose roll "
                             f"axis is on the ground: roll_centres must be (0, 0), got "
                             f"{self.roll_centres}")
        if carcass_damping_ratio is None:
            carcass_damping_ratio = params["tyre.carcass_damping_ratio"] if relaxation else 0.0
        elif not relaxation:
            raise ValueError("carcass_damping_ratio acts on the tyre deflection states: it "
                             "needs relaxation = True")
        if not float(carcass_damping_ratio) >= 0.0:
            raise ValueError(f"carcass_damping_ratio = {carcass_damping_ratio!r}: must be >= 0")
        self.carcass_damping_ratio = float(carcass_damping_ratio)
        d = self.derived
        self.mass = d.total_mass
        self.yaw_inertia = total_yaw_inertia(params, d)
        self.a, self.b = d.cg_to_front_axle, d.cg_to_rear_axle
        self.cg_height = d.cg_height
        self._roll = self._roll_model() if self.roll_dof else None
        self.lateral_transfer = self._lateral_coefficients()   # (front, rear) N per m/s^2
        self.longitudinal_transfer = self.mass * self.cg_height / (2 * params.wheelbase)
        self._wheel = self._wheel_table()
        self._const = self._constants()

    @classmethod
    def configured(cls, params: VehicleParams, tyre=None, configuration: str = "dynamic",
                   **options) -> "PlanarModel":
        """A model with one of :data:`CONFIGURATIONS` (``options`` override its entries)."""
        if configuration not in CONFIGURATIONS:
            raise ValueError(f"configuration = {configuration!r}: use one of "
                             f"{', '.join(CONFIGURATIONS)}")
        model = cls(params, tyre, **dict(CONFIGURATIONS[configuration], **options))
        model.configuration = configuration
        return model

    configuration = None

    def options(self) -> dict:
        """The model's options, for reports."""
        return {"configuration": self.configuration, "load_transfer": self.load_transfer,
                "roll_stiffness": self.roll_stiffness, "roll_shift": self.roll_shift,
                "unsprung_path": self.unsprung_path, "roll_dof": self.roll_dof,
                "relaxation": self.relaxation,
                "carcass_damping_ratio": self.carcass_damping_ratio,
                "roll_centres": list(self.roll_centres),
                "compliance_steer": [list(c) for c in self.compliance_steer]}

    # -- load transfer ----------------------------------------------------------------------
    def _rolling_masses(self) -> tuple[float, float, float]:
        """(e, J, h_arm): first moment [kg m] and moment of inertia [kg m^2] of the masses
        that roll with the body about the roll axis, and the sprung CG's height above it."""
        p, d = self.params, self.derived
        zf, zr = self.roll_centres
        h_arm = p.cg_height - (zf + (zr - zf) * p.a / p.wheelbase)
        e = p.sprung_mass * h_arm
        j = p["mass.roll_inertia"] + p.sprung_mass * h_arm ** 2
        if self.unsprung_path == "body":
            for axle, ad in ((p.front, d.front), (p.rear, d.rear)):
                z = ad.wheel_centre_height
                e += 2 * axle.unsprung_mass * z
                j += 2 * (axle.unsprung_mass * z * z + UPRIGHT_INERTIA
                          + WHEEL_TRANSVERSE_INERTIA * axle.wheel_spin_inertia)
        return e, j, h_arm

    def _direct_transfer(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """Per axle, the moments [N m per m/s^2] that reach the axle's tyres without rolling
        the body: (Milliken's geometric term m_s,axle z_RC, the unsprung masses' moment
        with ``unsprung_path="axle"``)."""
        p, d = self.params, self.derived
        L = p.wheelbase
        out = []
        for axle, ad, z_rc, share in ((p.front, d.front, self.roll_centres[0], p.b / L),
                                      (p.rear, d.rear, self.roll_centres[1], p.a / L)):
            unsprung = (2 * axle.unsprung_mass * ad.wheel_centre_height
                        if self.unsprung_path == "axle" else 0.0)
            out.append((p.sprung_mass * share * z_rc, unsprung))
        return tuple(out)

    def _roll_model(self) -> dict:
        """The roll degree of freedom's constants (docs/planar_model.md): per axle the
        suspension roll stiffness K_s and damping C, the tyres' K_t, the direct moment d and
        its parts d'' on the tyres and d' through the body, the axle's roll model."""
        p, d = self.params, self.derived
        e, j, _ = self._rolling_masses()
        direct = self._direct_transfer()
        axles = []
        for axle, ad, (geo, uns) in ((p.front, d.front, direct[0]), (p.rear, d.rear, direct[1])):
            dd = geo + uns
            ks = ad.roll_stiffness
            c = axle.damping * axle.track ** 2 / 2
            kt = 1.0 / (1.0 / ad.roll_stiffness_with_tyres - 1.0 / ks)
            if self.roll_stiffness == "suspension":
                model, on_tyres = ROLL_RIGID, dd
            elif c > 0.0:
                model, on_tyres = ROLL_SERIES_STATE, 0.0
            else:
                model, on_tyres = ROLL_SERIES_STATIC, dd * kt / (ks + kt)
            axles.append({"ks": ks, "c": c, "kt": kt, "d": dd, "model": model,
                          "on_tyres": on_tyres, "through_body": dd - on_tyres,
                          "track": axle.track})
        return {"e": e, "j": j, "axles": axles}

    def _lateral_coefficients(self) -> tuple[float, float]:
        """Per-wheel load change [N] per m/s^2 of steady ay (right wheel gains, left loses):
        the quasi-static law, or the roll degree of freedom's steady state (without the
        wheels' gyroscopic moment)."""
        p, d = self.params, self.derived
        L, m, h = p.wheelbase, self.mass, self.cg_height
        tf, tr = p.front.track, p.rear.track
        if self.load_transfer == "geometric":
            return (self.b / L) * m * h / tf, (self.a / L) * m * h / tr
        if self.roll_dof:
            rm = self._roll
            keff, tyres, body = [], [], 0.0
            for ax in rm["axles"]:
                series = ax["model"] != ROLL_RIGID
                keff.append(ax["ks"] * ax["kt"] / (ax["ks"] + ax["kt"]) if series else ax["ks"])
                share = ax["kt"] / (ax["ks"] + ax["kt"]) if series else 1.0
                tyres.append(ax["d"] * share)
                body += ax["d"] * (1.0 - share)
            phi = (rm["e"] + body) / (sum(keff) - rm["e"] * GRAVITY)   # rad per m/s^2
            return tuple((k * phi + dt) / ax["track"]
                         for k, dt, ax in zip(keff, tyres, rm["axles"]))
        attr = "roll_stiffness" if self.roll_stiffness == "suspension" else \
            "roll_stiffness_with_tyres"
        kf, kr = getattr(d.front, attr), getattr(d.rear, attr)
        moment, _, _ = self._rolling_masses()
        if self.roll_shift:
            moment *= (kf + kr) / (kf + kr - moment * GRAVITY)
        direct = self._direct_transfer()
        return tuple((k / (kf + kr) * moment + geo + uns) / axle.track
                     for k, (geo, uns), axle in ((kf, direct[0], p.front),
                                                 (kr, direct[1], p.rear)))

    def wheel_loads(self, ax, ay) -> np.ndarray:
        """Quasi-static (for ``roll_dof``: steady-state) loads [N], shape (..., 4) in fl, fr,
        rl, rr order, not clipped."""
        ax = np.asarray(ax, dtype=float)[..., None]
        ay = np.asarray(ay, dtype=float)[..., None]
        w = self._wheel
        side = np.array(CORNER_SIDE, dtype=float)
        cay = -side * np.array([self.lateral_transfer[a] for a in CORNER_AXLE])
        return w[:, W_FZ0] + cay * ay + w[:, W_CAX] * ax

    # -- tables for the kernel --------------------------------------------------------------
    def _wheel_table(self) -> np.ndarray:
        p, d, tyre = self.params, self.derived, self.tyre
        ds = drive_split(p)
        bf = p["brakes.front_fraction"]
        bs = (bf, 1.0 - bf)
        w = np.zeros((4, NWC))
        for i in range(4):
            axle_i, side = CORNER_AXLE[i], CORNER_SIDE[i]
            axle = p.axles[axle_i]
            ad = (d.front, d.rear)[axle_i]
            w[i, W_X] = self.a if axle_i == 0 else -self.b
            w[i, W_Y] = side * axle.track / 2
            w[i, W_FZ0] = ad.static_corner_load
            if self.roll_dof:   # the loop's ay only reaches the tyres' direct part
                w[i, W_CAY] = -side * self._roll["axles"][axle_i]["on_tyres"] / axle.track
            else:
                w[i, W_CAY] = -side * self.lateral_transfer[axle_i]
            w[i, W_CAX] = (-1.0 if axle_i == 0 else 1.0) * self.longitudinal_transfer
            w[i, W_R0] = tyre.unloaded_radius
            w[i, W_KZ] = tyre.vertical_stiffness
            w[i, W_IW] = axle.wheel_spin_inertia
            w[i, W_DSPLIT] = ds[axle_i] / 2
            w[i, W_BSPLIT] = bs[axle_i] / 2
            w[i, W_SIDX] = 0.0 if side > 0 else 1.0
            w[i, W_KFY], w[i, W_KMZ] = self.compliance_steer[axle_i]
            w[i, W_AXLE] = axle_i
            if self.relaxation:
                fz0 = ad.static_corner_load
                sig = np.asarray(tyre.relaxation_lengths(fz0, side), dtype=float).reshape(-1)
                w[i, W_SIGK], w[i, W_SIGA] = sig[:2]
                # carcass damping and the stiffnesses that turn it into slip, at the static
                # load (vehicle.contact's friction-bounded Kelvin-Voigt carcass)
                zeta = self.carcass_damping_ratio
                w[i, W_CKAPPA] = tyre.slip_stiffness(fz0, side)
                w[i, W_CALPHA] = tyre.cornering_stiffness(fz0, side)
                w[i, W_CX] = carcass_damping(w[i, W_CKAPPA], w[i, W_SIGK],
                                             axle.wheel_spin_inertia / tyre.unloaded_radius ** 2,
                                             zeta)
                w[i, W_CY] = carcass_damping(w[i, W_CALPHA], w[i, W_SIGA], fz0 / GRAVITY, zeta)
            else:
                w[i, W_SIGK] = w[i, W_SIGA] = 1.0
                w[i, W_CKAPPA] = w[i, W_CALPHA] = 1.0
        return w

    def _constants(self) -> np.ndarray:
        p = self.params
        c = np.zeros(NK)
        c[K_M], c[K_IZ], c[K_WB] = self.mass, self.yaw_inertia, p.wheelbase
        c[K_HTF] = p.front.track / 2
        c[K_ACK] = p["steering.ackermann"]
        c[K_SMAX] = p["steering.max_road_wheel_angle"]
        c[K_TMAX] = p["driveline.max_torque"]
        c[K_PMAX] = p["driveline.max_power"]
        c[K_VLOW] = p["tyre.low_speed"]
        c[K_MU] = 1.0
        c[K_COMP] = float(any(a != 0.0 or b != 0.0 for a, b in self.compliance_steer))
        c[K_RELAX] = float(self.relaxation)
        c[K_NS] = NS if (self.relaxation or self.roll_dof) else S_UX   # states integrated
        if self.roll_dof:
            rm = self._roll
            c[K_ROLL] = 1.0
            c[K_E], c[K_J] = rm["e"], rm["j"]
            c[K_DP] = sum(ax["through_body"] for ax in rm["axles"])
            for k, ax in enumerate(rm["axles"]):
                c[K_KS + k], c[K_C + k], c[K_KT + k] = ax["ks"], ax["c"], ax["kt"]
                c[K_D + k], c[K_RM + k] = ax["d"], ax["model"]
                c[K_DT + k], c[K_TR + k] = ax["on_tyres"], ax["track"]
        else:
            c[K_TR], c[K_TR1] = p.front.track, p.rear.track
        return c

    def _tyre_rows(self) -> np.ndarray:
        left = np.asarray(self.tyre.params_for(1), dtype=float)
        right = np.asarray(self.tyre.params_for(-1), dtype=float)
        return np.stack([left, right])

    def static_wheel_speed(self, vx) -> np.ndarray:
        """Free-rolling spin [rad/s] at speed vx and the static loads, (..., 4)."""
        w = self._wheel
        re = np.array([effective_rolling_radius(r, fz / kz)
                       for r, fz, kz in zip(w[:, W_R0], w[:, W_FZ0], w[:, W_KZ])])
        return np.asarray(vx, dtype=float)[..., None] / re

    def simulate(self, t_end: float, dt: float = 1e-3, **kw) -> "PlanarResult":
        """Run cases of this car; see :func:`simulate_cases` for the arguments."""
        return simulate_cases([self], t_end, dt, **kw)


# ---- inputs -----------------------------------------------------------------------------
def _one_input(value, t_half: np.ndarray, n_steps: int, name: str) -> np.ndarray:
    """One case's input on the half-step grid, shape (2 n_steps + 1,)."""
    m = t_half.size
    if value is None:
        return np.zeros(m)
    if callable(value):
        try:
            v = np.asarray(value(t_half), dtype=float)
        except Exception:
            v = None
        if v is None or v.shape != t_half.shape:
            v = np.array([float(value(float(t))) for t in t_half])
        return v
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0:
        return np.full(m, float(arr))
    if arr.ndim == 1:
        if arr.size != n_steps + 1:
            raise ValueError(f"{name}: a sample array needs n_steps + 1 = {n_steps + 1} values "
                             f"(one per step time), got {arr.size}")
        out = np.empty(m)
        out[0::2] = arr
        out[1::2] = 0.5 * (arr[:-1] + arr[1:])
        return out
    raise ValueError(f"{name}: expected a scalar, a callable or a 1-D array per case")


def _input_grid(value, t_half, n_steps, name) -> np.ndarray:
    """(rows, 2 n_steps + 1) with rows 1 (shared) or one per case."""
    if isinstance(value, (list, tuple)):
        return np.stack([_one_input(v, t_half, n_steps, name) for v in value])
    if isinstance(value, np.ndarray) and value.ndim == 2:
        return np.stack([_one_input(v, t_half, n_steps, name) for v in value])
    return _one_input(value, t_half, n_steps, name)[None, :]


def _per_case(value, n, name) -> np.ndarray:
    arr = np.atleast_1d(np.asarray(value, dtype=float))
    if arr.size == 1:
        return np.full(n, float(arr[0]))
    if arr.size != n:
        raise ValueError(f"{name}: {arr.size} values for {n} cases")
    return arr


# ---- results ----------------------------------------------------------------------------
@dataclass
class PlanarResult:
    """Channels of a planar run: ``time`` (n_out,), all others (n_cases, n_out)."""

    channels: dict[str, np.ndarray]
    meta: dict = field(default_factory=dict)

    def __getitem__(self, name: str) -> np.ndarray:
        return channel(self.channels, name)

    @property
    def n_cases(self) -> int:
        return self.channels["vx"].shape[0]

    @property
    def time(self) -> np.ndarray:
        return self.channels["time"]

    def case(self, i: int) -> dict[str, np.ndarray]:
        """1-D channels of case ``i``."""
        return {k: (v if k == "time" else v[i]) for k, v in self.channels.items()}



# ---- entry points -----------------------------------------------------------------------
def simulate_cases(models, t_end: float, dt: float = 1e-3, *, steer=0.0, speed=None,
                   drive=None, brake=None, v0=None, mode: str = "prescribed",
                   fx_mode: str = "implied", mu=1.0, n_cases: int | None = None,
                   output_every: int = 1, tol: float = 1e-9, max_iter: int = 8,
                   backend: str = "auto") -> PlanarResult:
    """Integrate planar cases with fixed-step RK4 (docs/planar_model.md).

    Parameters
    ----------
    models : PlanarModel or list of PlanarModel
        One model for all cases, or one per case (all with the same tyre model type).
    t_end, dt : float
        Duration and step [s]; ``t_end / dt`` must be (close to) an integer.
    steer : input
        Mean road-wheel steer [rad], positive left. An input is a scalar, a callable of time
        (called with an array of times; scalar calls as a fallback), a 1-D array of samples
        at the step times k dt (k = 0..n_steps; linear in between), a 2-D array (n_cases or
        1, n_steps + 1), or a list with one of these per case.
    speed : input, mode "prescribed"
        Speed of G, vx [m/s] (required in that mode).
    drive, brake : inputs, mode "free"
        Total wheel drive torque and brake torque [N m] (default 0).
    v0 : float or per-case values, mode "free"
        Initial speed [m/s] (wheels start free-rolling).
    mode : "prescribed" or "free";  fx_mode : "implied" or "distributed" (prescribed only)
    mu : road friction scale, scalar or one per case
    n_cases : int, optional
        Number of cases when no input says it (inputs are shared otherwise).
    output_every : int
        Record every k-th step (must divide the number of steps).
    tol, max_iter : algebraic-loop tolerance [m/s^2] and maximum evaluations per stage.
    backend : "auto" (compiled for the shipped tyres), "compiled" or "numpy" (the same
        equations run around ``tyre.forces``, the path of a user's Python tyre).
    """
    models = [models] if isinstance(models, PlanarModel) else list(models)
    _choice("mode", mode, ("prescribed", "free"))
    _choice("fx_mode", fx_mode, ("implied", "distributed"))
    _choice("backend", backend, ("auto", "compiled", "numpy"))
    if not dt > 0 or not t_end > 0:
        raise ValueError("t_end and dt must be > 0")
    n_steps = int(round(t_end / dt))
    if abs(n_steps * dt - t_end) > 1e-9 * max(1.0, t_end):
        raise ValueError(f"t_end = {t_end} is not a whole number of steps dt = {dt}")
    every = int(output_every)
    if every < 1 or n_steps % every:
        raise ValueError(f"output_every = {output_every} must divide the {n_steps} steps")
    t_half = np.arange(2 * n_steps + 1) * (dt / 2)

    steer_g = _input_grid(steer, t_half, n_steps, "steer")
    if mode == "prescribed":
        if speed is None:
            raise ValueError("mode 'prescribed' needs speed (the CG speed vx(t))")
        u1 = _input_grid(speed, t_half, n_steps, "speed")
        u2 = np.gradient(u1, dt / 2, axis=1) if u1.shape[1] > 1 else np.zeros_like(u1)
        code = MODE_IMPLIED if fx_mode == "implied" else MODE_DISTRIBUTED
    else:
        if v0 is None:
            raise ValueError("mode 'free' needs v0 (initial speed)")
        u1 = _input_grid(drive, t_half, n_steps, "drive")
        u2 = _input_grid(brake, t_half, n_steps, "brake")
        code = MODE_FREE
    counts = [steer_g.shape[0], u1.shape[0], u2.shape[0], np.size(mu), len(models)]
    if mode == "free":
        counts.append(np.size(v0))
    n = max(counts + ([n_cases] if n_cases else []))
    for c, what in zip(counts, ("steer", "speed/drive", "brake", "mu", "models", "v0")):
        if c not in (1, n):
            raise ValueError(f"{what}: {c} cases where {n} are run")
    if len(models) == 1:
        models = models * n
    kinds = {_kernel_id(mdl.tyre) for mdl in models}
    if len({type(mdl.tyre) for mdl in models}) > 1:
        raise ValueError("all cases of one run must use the same tyre model type")
    kid = kinds.pop() if len(kinds) == 1 else None
    if backend == "compiled" and kid is None:
        raise ValueError("backend 'compiled' needs a shipped tyre (linear, fiala, "
                         "magic_formula) with numba enabled")
    use_compiled = kid is not None and backend != "numpy"

    cst = np.stack([mdl._const for mdl in models])
    cst[:, K_MU] = _per_case(mu, n, "mu")
    wcs = np.stack([mdl._wheel for mdl in models])
    s0 = np.zeros((n, NS))
    if mode == "prescribed":
        vstart = (u1[:, 0] if u1.shape[0] == n else np.full(n, u1[0, 0]))
    else:
        vstart = _per_case(v0, n, "v0")
    s0[:, S_VX] = vstart
    for i, mdl in enumerate(models):
        s0[i, S_OM:S_OM + 4] = mdl.static_wheel_speed(vstart[i])
    n_out = n_steps // every + 1
    out = np.zeros((n, n_out, NCH))
    stats = np.zeros((n, 4))
    grids = (np.ascontiguousarray(steer_g), np.ascontiguousarray(u1),
             np.ascontiguousarray(u2))
    wall = _time.perf_counter()
    if use_compiled:
        rows = [mdl._tyre_rows() for mdl in models]
        tps = np.zeros((n, 2, max(r.shape[1] for r in rows)))
        for i, r in enumerate(rows):
            tps[i, :, :r.shape[1]] = r
        _integrate(kid, cst, wcs, tps, *grids, code, s0, float(dt), n_steps, every,
                   float(tol), int(max_iter), out, stats)
    else:
        if len({id(mdl.tyre) for mdl in models}) > 1:
            raise ValueError("the Python-tyre path needs one tyre object for all cases")
        _integrate_python(models[0].tyre, cst, wcs, np.zeros((n, 2, 1)), *grids, code, s0,
                          float(dt), n_steps, every, float(tol), int(max_iter), out, stats)
    wall = _time.perf_counter() - wall

    ch: dict[str, np.ndarray] = {"time": np.arange(n_out) * (every * dt)}
    for c, name in enumerate(SCALARS):
        ch[name] = np.ascontiguousarray(out[:, :, c])
    ch["speed"] = np.hypot(ch["vx"], ch["vy"])
    c = NSC
    for q in WHEEL_QUANTITIES:
        for corner in CORNERS:
            ch[f"{q}_{corner}"] = np.ascontiguousarray(out[:, :, c])
            c += 1
    options = []
    for mdl in models:
        o = mdl.options()
        if o not in options:
            options.append(o)
    meta = {
        "model": "planar four-wheel (Blundell & Harty eq. 6.28-6.38, ISO signs; "
                 "docs/planar_model.md)",
        "mode": mode, "fx_mode": fx_mode if mode == "prescribed" else None,
        "load_transfer": sorted({mdl.load_transfer for mdl in models}),
        "options": options,
        "tyre": type(models[0].tyre).__name__, "dt": dt, "t_end": t_end, "n_cases": n,
        "backend": "compiled" if use_compiled else "numpy",
        "wall_time_s": wall, "real_time_factor": t_end * n / wall if wall > 0 else math.inf,
        "loop_tol": tol, "loop_max_iter": max_iter,
        "loop_evaluations_mean": float(np.sum(stats[:, 0]) / max(1.0, np.sum(stats[:, 1]))),
        "loop_evaluations_max": int(np.max(stats[:, 2])),
        "loop_residual_max": float(np.max(stats[:, 3])),
    }
    return PlanarResult(channels=ch, meta=meta)


def simulate_planar(params: VehicleParams, tyre=None, *, t_end: float, dt: float = 1e-3,
                    load_transfer: str = "roll_stiffness", **kw) -> PlanarResult:
    """Convenience: ``simulate_cases(PlanarModel(params, tyre, load_transfer=...), ...)``."""
    return simulate_cases(PlanarModel(params, tyre, load_transfer=load_transfer), t_end, dt,
                          **kw)


__all__ = ["CONFIGURATIONS", "PlanarModel", "PlanarResult", "simulate_cases",
           "simulate_planar", "tyre_forces", "tyre_relaxation"]

"""The car's highest natural frequency and the largest timestep MuJoCo integrates it stably.

Which parts of the car the integrator treats explicitly (MuJoCo 4, ``implicitfast`` and
``implicit``; measured on a one-joint model: a joint spring of frequency w diverges from
w dt = 2 on whatever the integrator, its joint damping does not):

* implicit: joint and tendon damping (the suspension dampers) and actuator velocity gains,
  through M + dt D in the velocity update;
* explicit (semi-implicit Euler: the new velocity moves the position): joint and tendon
  springs (suspension springs, anti-roll bars, body torsion, compliant links), actuator
  position gains, and every force of the tyre kernel, which MuJoCo sees as an applied force
  (the tyre's vertical spring and damper, the low-speed damping on the slip velocities);
* explicit (forward Euler): the tyre deflection states u_x, u_y (actuator activations whose
  rate the kernel writes from the state before the step) and what they drive (vehicle.contact).
* constraints (travel stops, rigid links) are solved by the constraint solver with their
  own reference dynamics (``refsafe``): not counted. The steer servo's stiffness is an
  actuator position gain (explicit), its damping and the brake damper velocity gains
  (implicit).

Mechanical modes: the model linearised at its design state at rest -- mass matrix M,
stiffness K = -d(qfrc_smooth)/dq and damping -d(qfrc_smooth)/dqvel by central differences
with the tyre kernel running, the damping split into the implicit part (qfrc_passive and
qfrc_actuator) and the explicit rest, the equality constraints' directions removed (their
null space) -- give the generalised eigenproblem K v = w^2 M v. Each mode with
zeta_i = v'D_i v / 2w, zeta_e = v'D_e v / 2w (v'Mv = 1) is the scalar map
    v+ (1 + 2 zeta_i w h) = v (1 - 2 zeta_e w h) - h w^2 x,   x+ = x + h v+,
stable while its amplification matrix has spectral radius <= 1 (undamped: w h < 2).

Tyre-state modes, per wheel, linear range, at every speed V from 0 to ``MAX_SPEED``
(the transient formulation; the steady one, "usable at speed only", makes the tyre a damper
C / max(|V|, low_speed) on the wheel's spin, stable above V = R^2 C h / (2 I): reported as a
speed, not a timestep):
* spin: u' = R dOmega - (V/sigma) u, I dOmega' = -R [(C/sigma) u + c_x u' + c_low w(V) R dOmega];
* braked (the wheel held by its brake): u' = -dV - (V/sigma) u, m dV' = (C/sigma) u + c_x u'
  - c_low w(V) dV with m the corner's share of the car;
* lateral: u' = dV_y - (V/sigma_a) u, m dV_y' = -(C_a/sigma_a) u - c_y u' - c_low w(V) dV_y;
forward Euler on s' = A s is stable while |1 + h lambda| <= 1 for every eigenvalue, with the
low-speed damping c_low capped for the timestep as the pipeline caps it
(vehicle.contact.low_speed_damping_for). A mode with no damping at standstill (carcass
damping ratio and low-speed damping both zero) is stable at no timestep: reported, not a
reason to refuse a run (no smaller step would help at rest).

The largest stable timestep is the smallest of the modes' limits; :func:`analyse` names the
mode that sets it. Checked by experiment (tests/test_divergence.py): the sedan with 1e7 N/m
springs runs at 0.98 of the figure and diverges at 1.1 of it.
"""
from __future__ import annotations

import contextlib
import functools
import math
from dataclasses import dataclass, field

import mujoco
import numpy as np

from vehicle.contact import (H_WP, NWP, WP_CALPHA, WP_CKAPPA, WP_CLOW, WP_CX, WP_CY, WP_R0,
                             WP_SIGA, WP_SIGK, WP_TRANSIENT, WP_VLOW, low_speed_damping_for)
from vehicle.conventions import GRAVITY, kmh
from vehicle.derived import derive
from vehicle.formulas import effective_rolling_radius

MAX_SPEED = 100.0          # m/s: the speed range of the tyre-state modes (360 km/h)
MAX_TIMESTEP = 0.01        # s: the largest timestep a Simulation accepts
RIGID_BODY_HZ = 0.5        # Hz: below it a mode is the car's motion on its tyres
_EPS_Q = 1e-6              # m or rad, finite-difference steps
_EPS_V = 1e-4              # m/s or rad/s
_SPEEDS = np.concatenate([np.linspace(0.0, 4.0, 33), np.geomspace(5.0, MAX_SPEED, 24)])


class UnstableTimestep(ValueError):
    """A run's timestep is above the largest one that integrates the car stably."""


@dataclass
class Mode:
    """One mode: ``label`` (the joint or tyre state that moves most), undamped natural
    frequency [Hz], its implicit and explicit damping ratios, the largest stable timestep
    [s] (0: none), ``kind`` "mechanical" or "tyre state", and ``speed_floor`` [m/s], the
    speed below which it is unstable at the model's own timestep (the steady slips)."""

    label: str
    frequency_hz: float
    zeta_implicit: float
    zeta_explicit: float
    timestep_limit: float
    kind: str = "mechanical"
    speed_floor: float = 0.0   # m/s: stable only above it at the model's timestep


@dataclass
class Stability:
    """The analysis of one Simulation (see the module docstring)."""

    modes: list = field(default_factory=list)
    integrator: str = ""

    @property
    def highest(self) -> Mode:
        return max(self.modes, key=lambda m: m.frequency_hz)

    @property
    def limiting(self) -> Mode:
        return min(self.modes, key=lambda m: m.timestep_limit)

    @property
    def timestep_limit(self) -> float:
        """Largest stable timestep [s], the smallest mode limit over the modes that have one
        (``inf`` if none binds below MAX_TIMESTEP; 0 if some mode has no stable step)."""
        return self.limiting.timestep_limit

    def describe(self) -> str:
        h, lim = self.highest, self.limiting
        if lim.timestep_limit <= 0.0:
            step = (f"no timestep integrates the {lim.kind} mode '{lim.label}' stably (it has "
                    f"no damping at standstill)")
        elif math.isinf(lim.timestep_limit):
            step = f"every timestep up to {MAX_TIMESTEP * 1000:g} ms is stable"
        else:
            step = (f"largest stable timestep {lim.timestep_limit * 1000:.3g} ms "
                    f"({lim.kind} mode '{lim.label}', {lim.frequency_hz:.1f} Hz)")
        floor = max((m.speed_floor for m in self.modes), default=0.0)
        slow = (f"; the steady slips need at least {kmh(floor):.1f} km/h at this timestep"
                if floor > 0 else "")
        return (f"highest natural frequency {h.frequency_hz:.1f} Hz ({h.kind} mode "
                f"'{h.label}'); {step}{slow}; integrator {self.integrator}")

    def as_dict(self) -> dict:
        lim = self.timestep_limit
        return {"highest_natural_frequency_hz": self.highest.frequency_hz,
                "highest_mode": self.highest.label,
                "largest_stable_timestep_s": None if math.isinf(lim) else lim,
                "limiting_mode": self.limiting.label, "integrator": self.integrator,
                "modes": [m.__dict__ for m in sorted(self.modes, key=lambda m:
                                                     -m.frequency_hz)[:8]]}


# ------------------------------------------------------------------- mechanical modes --
def _bisect(stable, hi: float = MAX_TIMESTEP) -> float:
    """Largest h in (0, hi] with stable(h) (inf if stable(hi); 0 if stable at no h tried)."""
    if stable(hi):
        return math.inf
    lo = 0.0
    h = hi
    for _ in range(40):
        h *= 0.5
        if stable(h):
            lo = h
            break
    else:
        return 0.0
    if lo < 1e-6:      # below a microsecond: no timestep in practice
        return 0.0
    hi = 2 * lo
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if stable(mid) else (lo, mid)
    return lo


def _mode_limit(w: float, r_i: float, r_e: float) -> float:
    """Largest stable h of one mode (the map of the module docstring): r_i = 2 zeta_i w and
    r_e = 2 zeta_e w per second."""
    def stable(h):
        a = 1.0 / (1.0 + h * r_i)
        b = 1.0 - h * r_e
        m = np.array([[1.0 - a * h * h * w * w, a * b * h], [-a * h * w * w, a * b]])
        return float(np.max(np.abs(np.linalg.eigvals(m)))) <= 1.0 + 1e-9
    return _bisect(stable)


def _dense_rows(m, d, rows) -> np.ndarray:
    """Rows of the constraint Jacobian efc_J as a dense (len(rows), nv) array."""
    if not mujoco.mj_isSparse(m):
        return d.efc_J.reshape(d.nefc, m.nv)[rows]
    out = np.zeros((len(rows), m.nv))
    for k, r in enumerate(rows):
        adr, nnz = d.efc_J_rowadr[r], d.efc_J_rownnz[r]
        out[k, d.efc_J_colind[adr:adr + nnz]] = d.efc_J[adr:adr + nnz]
    return out


def _car_blocks(sim) -> list[tuple[int, int]]:
    """The dof range of each car (a car's bodies, hence its dofs, are contiguous)."""
    starts = [ci.free_dof for ci in sim.car_index]
    ends = starts[1:] + [sim.model.nv]
    return list(zip(starts, ends))


def _generalised(sim) -> list[tuple]:
    """Per car: (dofs, M, K, D_implicit, D_explicit, J_equality) at the current state, the
    kernel running. The cars of a fleet do not interact, so dof j of every car is perturbed
    at once (as many model evaluations as one car has dofs, whatever the fleet's size)."""
    m, d = sim.model, sim.data
    blocks = _car_blocks(sim)
    width = max(b - a for a, b in blocks)

    def forces():
        sim.forward()
        return d.qfrc_smooth.copy(), d.qfrc_passive + d.qfrc_actuator

    q0, v0 = d.qpos.copy(), d.qvel.copy()
    cols = {"K": np.zeros((m.nv, width)), "D": np.zeros((m.nv, width)),
            "Di": np.zeros((m.nv, width))}
    dq = np.zeros(m.nv)
    for j in range(width):
        dofs = [a + j for a, b in blocks if a + j < b]
        fs = []
        for sgn in (1.0, -1.0):
            dq[:] = 0.0
            dq[dofs] = sgn * _EPS_Q
            d.qpos[:] = q0
            mujoco.mj_integratePos(m, d.qpos, dq, 1.0)
            fs.append(forces()[0])
        cols["K"][:, j] = -(fs[0] - fs[1]) / (2 * _EPS_Q)
        d.qpos[:] = q0
        fs = []
        for sgn in (1.0, -1.0):
            d.qvel[:] = v0
            d.qvel[dofs] += sgn * _EPS_V
            fs.append(forces())
        cols["D"][:, j] = -(fs[0][0] - fs[1][0]) / (2 * _EPS_V)
        cols["Di"][:, j] = -(fs[0][1] - fs[1][1]) / (2 * _EPS_V)
        d.qvel[:] = v0
    sim.forward()
    M = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, M)
    rows = [i for i in range(d.nefc) if d.efc_type[i] == mujoco.mjtConstraint.mjCNSTR_EQUALITY]
    J = _dense_rows(m, d, rows) if rows else np.zeros((0, m.nv))
    out = []
    for a, b in blocks:
        n = b - a
        K, D, Di = (cols[k][a:b, :n] for k in ("K", "D", "Di"))
        Jc = J[:, a:b]
        Jc = Jc[np.any(Jc != 0.0, axis=1)]
        out.append((np.arange(a, b), M[a:b, a:b], K, Di, D - Di, Jc))
    return out


def _dof_label(m, dof: int) -> str:
    j = int(m.dof_jntid[dof])
    name = m.joint(j).name or f"joint {j}"
    if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE:
        axis = ("x", "y", "z", "roll", "pitch", "yaw")[dof - int(m.jnt_dofadr[j])]
        return f"{name.rstrip('/')} {axis}"
    return name


def _step_map(Mr, Kr, Di, De, h):
    """The one-step map of (x, v) under the scheme of the module docstring."""
    n = Mr.shape[0]
    A = np.linalg.solve(Mr + h * Di, np.hstack([Mr - h * De, -h * Kr]))
    Av, Ax = A[:, :n], A[:, n:]
    return np.block([[np.eye(n) + h * Ax, h * Av], [Ax, Av]])   # rows: x+, v+ on (x, v)


def mechanical_modes(sim) -> list[Mode]:
    """The linearised model's modes: undamped frequencies and modal damping ratios (for
    the report), and the largest stable timestep of the whole linear system (the spectral
    radius of its one-step map, so that non-proportional and cross-coupled damping -- the
    rolling resistance's smoothed sign couples the body's speed to the wheels' torque --
    count as they are); the mode whose frequency is nearest the unstable eigenvalue at that
    timestep is the one named."""
    # the tyres' tangential forces are counted in the tyre-state modes, not here: the
    # low-speed damping (its rate depends on the timestep, the pipeline caps it) and the
    # steady slips (their damping C / max(|V|, low_speed) depends on the speed); with the
    # transient formulation and no low-speed damping they follow the (frozen) states
    pipe = sim.pipeline
    for w in range(len(sim.wheels)):
        pipe.fw[pipe.iw[H_WP] + w * NWP + WP_CLOW] = 0.0
        pipe.fw[pipe.iw[H_WP] + w * NWP + WP_TRANSIENT] = 1.0
    modes = []
    for dofs, M, K, D_i, D_e, J in _generalised(sim):
        modes += _block_modes(sim.model, dofs, M, K, D_i, D_e, J)
    return modes


def _block_modes(model, dofs, M, K, D_i, D_e, J) -> list[Mode]:
    from scipy.linalg import eigh, null_space

    N = null_space(J) if J.shape[0] else np.eye(M.shape[0])
    Mr, Kr, Dir, Der = (N.T @ X @ N for X in (M, K, D_i, D_e))
    lam, V = eigh(0.5 * (Kr + Kr.T), 0.5 * (Mr + Mr.T))
    modes = []
    # the car's rigid-body motion on its tyres (x, y, yaw, the wheels' spin: no spring in
    # this linearisation, the tyres' tangential forces being frozen) belongs to the
    # tyre-state modes: the step map is taken over the sprung modes only
    sprung = lam > (2 * math.pi * RIGID_BODY_HZ) ** 2
    for k in range(len(lam)):
        w = math.sqrt(max(lam[k], 0.0))
        v = V[:, k]
        full = N @ v
        energy = full * (M @ full)
        label = _dof_label(model, int(dofs[np.argmax(np.abs(energy))]))
        zi = float(v @ Dir @ v) / (2 * w) if w > 0 else 0.0
        ze = float(v @ Der @ v) / (2 * w) if w > 0 else 0.0
        modes.append(Mode(label, w / (2 * math.pi), zi, ze, math.inf))

    S = V[:, sprung]
    Ms, Ks, Dis, Des = (S.T @ X @ S for X in (Mr, Kr, Dir, Der))

    def stable(h):
        rho = np.max(np.abs(np.linalg.eigvals(_step_map(Ms, Ks, Dis, Des, h))))
        return rho <= 1.0 + 1e-9

    limit = _bisect(stable) if S.shape[1] else math.inf
    if math.isfinite(limit):
        # the growing eigenvalue just above the limit: its rotation per step is w h
        h = 1.02 * limit if limit > 0 else 1e-4
        ev = np.linalg.eigvals(_step_map(Ms, Ks, Dis, Des, h))
        w = abs(np.angle(ev[np.argmax(np.abs(ev))])) / h
        k = int(np.argmin([abs(2 * math.pi * m.frequency_hz - w) for m in modes]))
        modes[k].timestep_limit = limit
    return modes


# ----------------------------------------------------------------------- tyre states --
def _euler_limit(A_of_h) -> float:
    """Largest h with |1 + h lambda| <= 1 for every eigenvalue of the 2x2 matrices
    ``A_of_h(h) = (a11, a12, a21, a22)`` (arrays over the speeds)."""
    def stable(h):
        a11, a12, a21, a22 = A_of_h(h)
        half = 0.5 * (a11 + a22)
        root = np.sqrt((half * half - (a11 * a22 - a12 * a21)).astype(complex))
        return bool(np.all(np.abs(1.0 + h * (half + root)) <= 1.0 + 1e-12)
                    and np.all(np.abs(1.0 + h * (half - root)) <= 1.0 + 1e-12))
    return _bisect(stable)


def tyre_state_modes(sim) -> list[Mode]:
    """The three tyre-state modes of each wheel (module docstring), from the pipeline's own
    numbers (stiffnesses and relaxation lengths at the static load)."""
    pipe = sim.pipeline
    m = sim.model
    M = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, sim.data, M)
    derived = [derive(ci.params, ci.tyre) for ci in sim.car_index]
    out = []
    for w, wb in enumerate(sim.wheels):
        row = pipe.fw[pipe.iw[H_WP] + w * NWP:]
        ci = sim.car_index[wb.car]
        ad = (derived[wb.car].front, derived[wb.car].rear)[wb.axle]
        numbers = (float(row[WP_R0]), float(effective_rolling_radius(row[WP_R0], ad.static_tyre_deflection)),
                   float(M[wb.spin_dof, wb.spin_dof]), ad.static_corner_load / GRAVITY,
                   *(float(row[k]) for k in (WP_CKAPPA, WP_CALPHA, WP_SIGK, WP_SIGA, WP_CX,
                                             WP_CY, WP_VLOW)),
                   float(ci.params["tyre.low_speed_damping"]))
        prefix = f"{sim.cars[wb.car].name} " if sim.n_cars > 1 else ""
        if not ci.params["tyre.transient"]:
            # steady slips: the tyre is a damper C / max(|V|, low_speed) on the wheel's spin,
            # explicit, stable where h R^2 C / (I V) < 2: above a speed, not at a timestep
            r0, r, inertia = numbers[:3]
            floor = r * r * numbers[4] * sim.model.opt.timestep / (2 * inertia)
            out.append(Mode(f"{prefix}{wb.corner} tyre steady slip", 0.0, 0.0, 0.0,
                            math.inf, "tyre state", speed_floor=floor))
            continue
        for kind, f_hz, zeta, limit in _wheel_modes(numbers):
            out.append(Mode(f"{prefix}{wb.corner} tyre {kind}", f_hz, 0.0, zeta, limit,
                            "tyre state"))
    return out


@functools.lru_cache(maxsize=256)
def _wheel_modes(numbers: tuple) -> tuple:
    """(kind, frequency [Hz], explicit damping ratio, timestep limit [s]) of one wheel's
    spin, braked and lateral tyre-state modes."""
    r0, r, inertia, mass, ck, ca, sk, sa, cx, cy, vlow, c_nominal = numbers
    v = _SPEEDS
    weight = np.where(v < vlow, 0.5 * (1 + np.cos(np.pi * np.minimum(v / vlow, 1.0))), 0.0)
    one = np.ones_like(v)

    def spin(h):
        cl = low_speed_damping_for(c_nominal, inertia, r0, h)
        return (-v / sk, r * one, -(r / inertia) * (ck - cx * v) / sk,
                -(r * r / inertia) * (cx + cl * weight))

    def braked(h):
        cl = low_speed_damping_for(c_nominal, inertia, r0, h)
        return (-v / sk, -one, (ck - cx * v) / (sk * mass), -(cx + cl * weight) / mass)

    def lateral(h):
        cl = low_speed_damping_for(c_nominal, inertia, r0, h)
        return (-v / sa, one, -(ca - cy * v) / (sa * mass), -(cy + cl * weight) / mass)

    out = []
    for kind, fn, wn, rate in (("spin", spin, math.sqrt(r * r * ck / (sk * inertia)),
                                r * r * cx / inertia),
                               ("braked", braked, math.sqrt(ck / (sk * mass)), cx / mass),
                               ("lateral", lateral, math.sqrt(ca / (sa * mass)), cy / mass)):
        out.append((kind, wn / (2 * math.pi), rate / (2 * wn) if wn > 0 else 0.0,
                    _euler_limit(fn)))
    return tuple(out)


# --------------------------------------------------------------------------- analysis --
@contextlib.contextmanager
def _state_kept(sim):
    """Everything the analysis changes, restored afterwards."""
    m, d = sim.model, sim.data
    saved = mujoco.MjData(m)
    mujoco.mj_copyData(saved, m, d)
    arrays = [(a, a.copy()) for a in (m.eq_data, m.dof_frictionloss, m.tendon_lengthspring,
                                      sim.pipeline.out, sim.pipeline.cmd, sim.pipeline.fw)]
    fresh = getattr(sim, "_fresh", False)
    try:
        yield
    finally:
        mujoco.mj_copyData(d, m, saved)
        for a, c in arrays:
            a[...] = c
        sim._fresh = fresh


def analyse(sim) -> Stability:
    """The stability of ``sim``'s model at its design state at rest (module docstring)."""
    with _state_kept(sim):
        sim.reset(speeds=0.0)
        modes = mechanical_modes(sim) + tyre_state_modes(sim)
    integ = mujoco.mjtIntegrator(sim.model.opt.integrator).name.replace("mjINT_", "").lower()
    if integ not in ("implicitfast", "implicit", "euler"):
        raise NotImplementedError(f"stability analysis for the {integ} integrator")
    return Stability(modes=modes, integrator=integ)


"""Frequency responses and closed-form RMS of the linear ride model (vehicle.analytic.ride)
against its own time-domain integration, and their limits and symmetries.

Independent references: the model's state equation integrated exactly for a sinusoidal
road (first-order hold, matrix exponential), fitted by least squares; the long-wave
limits of a car on a road (the body follows, the suspension does not move); the variance
of the model's time response over one full period of a generated road (the random-phase
series has exactly the class PSD per line, vehicle.roughness), against the integral of
|H|^2 S over the band. For the lateral options: vehicle.derived's wheel-spin gyroscope
(the roll gradient's term), the roll of the vertical-only model (the tilted normal and the
tyre forces that balance it cancel in roll at the contact points), the Fiala tyre's
closed-form trail and its Gaussian moments (statistical linearisation), and MuJoCo itself
for the steer servo (the compiled car's steered inertia, the servo's response).
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from vehicle import comfort
from vehicle.analytic.ride import RideModel
from vehicle.conventions import CORNERS
from vehicle.road import Road
from vehicle.roughness import Roughness

V = 60 / 3.6
OUTPUTS = ["heave", "pitch", "roll", "fz_fl", "fz_rr", "travel_fl", "travel_rl"]
LATERAL = ["sway", "yaw", "steer", "steer_command", "fy_fl", "fy_rr"]
CHANNEL = {"sway": "y"}          # the result channel of an output, where it differs


@pytest.fixture(scope="module")
def sedan(sedan_tyre):
    p, tyre = sedan_tyre
    return {"plain": RideModel(p, tyre),
            "full": RideModel(p, tyre, gravity=True, unsprung_inertia=True, lateral=True,
                              yaw=True, longitudinal=True, crossfall=True,
                              driver_preview=10.0, gyroscopic=True, aligning=True,
                              steering_lag=True, driver_sample=0.005, slip_rms=0.003,
                              integrator_step=1e-3),
            "mf": _magic_formula_model()}


def _magic_formula_model():
    """Every option, on the sedan with its Magic Formula tyre (which has camber thrust)."""
    from vehicle.params import load_preset
    from vehicle.tyres import make_tyre

    p = load_preset("sedan", {"tyre.model": "magic_formula"})
    return RideModel(p, make_tyre(p), gravity=True, unsprung_inertia=True, lateral=True,
                     yaw=True, longitudinal=True, crossfall=True, driver_preview=10.0,
                     gyroscopic=True, aligning=True, steering_lag=True, driver_sample=0.005,
                     slip_rms=0.003, camber=True)


def _fit(t, y, w):
    """H with y = Re(H e^{jwt}) + offset + drift (least squares)."""
    basis = np.column_stack([np.cos(w * t), np.sin(w * t), np.ones_like(t), t - t.mean()])
    (c, s, _, _), *_ = np.linalg.lstsq(basis, y, rcond=None)
    return complex(c, -s)


@pytest.mark.parametrize("name", ["plain", "full", "mf"])
@pytest.mark.parametrize("f", [0.8, 1.5, 11.0])
def test_frequency_response_is_the_steady_state_of_the_state_equation(sedan, name, f):
    """A sine under the front-left wheel only: the steady response of the integrated
    state equation equals H(jw) (0.3 %, 0.3 deg: fitting over whole periods)."""
    model = sedan[name]
    w = 2 * math.pi * f
    periods = 40 if f < 5 else 200
    dt = 1.0 / (f * 1000)      # the hold is exact for linear pieces: (w dt)^2 / 12 error
    t = np.arange(0, periods / f + dt / 2, dt)
    u = np.zeros((t.size, 10))
    u[:, 0] = 1e-3 * np.cos(w * t)
    u[:, 4] = -1e-3 * w * np.sin(w * t)
    u[:, 8] = u[:, 0]                        # paper law's rb: unused with the relative law
    X = model.integrate(t, u, speed=V)
    r = model.result(t, X, u, V * t, meta={"speed": V})
    outputs = OUTPUTS + (LATERAL if name != "plain" else [])
    H = model.wheel_frequency_response([f], outputs, V)[:, 0, 0]
    last = t >= t[-1] - 10 / f                # the last ten periods (transients gone)
    for o, h in zip(outputs, H):
        y = r[CHANNEL.get(o, o)] - (model.static_load[CORNERS.index(o[-2:])]
                                    if o.startswith("fz") else 0.0)
        got = _fit(t[last], y[last], w) / 1e-3
        assert abs(got) == pytest.approx(abs(h), rel=3e-3, abs=1e-9 * abs(H).max()), o
        if abs(h) > 1e-3 * np.abs(H).max():
            assert np.degrees(abs(np.angle(got / h))) < 0.3, o


def test_long_waves_the_body_follows_the_road(sedan):
    rough_in = Roughness(gd0=1e-4, road_class=None, coherence="in_phase", length=500)
    rough_anti = Roughness(gd0=1e-4, road_class=None, coherence="anti_phase", length=500)
    model = sedan["full"]
    f = [0.02]
    h = dict(zip(OUTPUTS, model.road_frequency_response(f, OUTPUTS, V, rough_in)[:, 0]))
    assert abs(h["heave"]) == pytest.approx(1.0, abs=0.02)
    for o in ("travel_fl", "travel_rl"):
        assert abs(h[o]) < 0.02
    assert abs(h["fz_fl"]) < 0.05 * model.kt
    assert abs(h["roll"]) < 1e-9                         # in-phase: no roll
    a = dict(zip(OUTPUTS, model.road_frequency_response(f, OUTPUTS, V, rough_anti)[:, 0]))
    assert abs(a["heave"]) < 1e-9 and abs(a["pitch"]) < 1e-9     # anti-phase: roll only
    # the plain model's body rolls with the road: left up by 1, right down by 1 -> 2 / track
    # (ISO: positive); with gravity and the crossfall the weight's component down the
    # slope rolls it further (m g h / K_roll, less the pendulum: the full model)
    t = model.params.front.track
    p = dict(zip(OUTPUTS, sedan["plain"].road_frequency_response(f, OUTPUTS, V,
                                                                 rough_anti)[:, 0]))
    assert p["roll"].real == pytest.approx(2 / t, rel=0.01)
    assert a["roll"].real > 1.05 * 2 / t


def test_seat_acceleration_is_the_second_derivative(sedan):
    model = sedan["plain"]
    f = np.array([0.7, 2.0, 9.0])
    seat = comfort.SeatPoint()
    r = seat.body_offset(model.params)
    H = model.wheel_frequency_response(f, ["heave", "pitch", "roll", "seat_acceleration"], V)
    z = H[0] - r[0] * H[1] + r[1] * H[2]
    assert np.allclose(H[3], -(2 * np.pi * f) ** 2 * z, rtol=1e-9)


@pytest.mark.parametrize("coherence", ["isotropic", "anti_phase"])
def test_closed_form_rms_is_the_model_time_response(sedan_tyre, coherence):
    """Over one whole period of a generated road the model's time-domain RMS equals the
    closed form (integral of |H|^2 S) within 1 %: the per-line power is exact."""
    p, tyre = sedan_tyre
    model = RideModel(p, tyre, gravity=True, unsprung_inertia=True, longitudinal=True)
    period = 300.0
    rough = Roughness("C", coherence=coherence, length=period + 80.0, period=period,
                      track=p.front.track, seed=7, n_max=4.0, x_start=0.0)
    road = Road(roughness=rough)
    lead = 3.0                                           # s for the transient to decay
    # start with the rear axle past the fade-in: x_cg from fade + b
    x0 = rough.fade + p.b
    dt = 0.002
    r = model.simulate(road, V, lead + period / V, dt=dt, x0=x0)
    t = r["time"]
    win = t >= lead
    win &= t < lead + period / V
    outs = ["fz_fl", "fz_rr", "travel_fl", "travel_rl", "heave", "pitch", "roll"]
    closed = model.rms_over_road(outs, V, rough)
    for o in outs:
        y = r[o][win]
        got = float(np.sqrt(np.mean((y - y.mean()) ** 2)))
        if coherence == "anti_phase" and o in ("heave", "pitch"):
            assert got < 1e-6 * closed["roll"] * 1000     # symmetric car: no heave, pitch
            continue
        assert got == pytest.approx(closed[o], rel=0.01), o


def test_options_are_checked(sedan_tyre):
    p, tyre = sedan_tyre
    with pytest.raises(ValueError, match="yaw option needs lateral"):
        RideModel(p, tyre, yaw=True)
    with pytest.raises(ValueError, match="crossfall option needs lateral"):
        RideModel(p, tyre, crossfall=True)
    with pytest.raises(ValueError, match="camber option needs lateral"):
        RideModel(p, tyre, camber=True)
    with pytest.raises(ValueError, match="integrator_step = -0.001"):
        RideModel(p, tyre, integrator_step=-0.001)
    with pytest.raises(ValueError, match="driver_preview"):
        RideModel(p, tyre, lateral=True, driver_preview=10.0)
    with pytest.raises(ValueError, match="speed > 0"):
        RideModel(p, tyre, longitudinal=True).state_space(0.0)
    with pytest.raises(ValueError, match="gyroscopic option needs yaw"):
        RideModel(p, tyre, lateral=True, gyroscopic=True)
    with pytest.raises(ValueError, match="aligning option needs yaw"):
        RideModel(p, tyre, lateral=True, aligning=True)
    with pytest.raises(ValueError, match="need driver_preview"):
        RideModel(p, tyre, lateral=True, yaw=True, steering_lag=True)
    with pytest.raises(ValueError, match="driver_sample = -0.005"):
        RideModel(p, tyre, lateral=True, yaw=True, driver_preview=10.0, driver_sample=-0.005)
    with pytest.raises(ValueError, match="slip_rms"):
        RideModel(p, tyre, lateral=True, slip_rms=[0.01, 0.01, -0.01, 0.01])
    with pytest.raises(ValueError, match="fy_fl.*needs the model option"):
        RideModel(p, tyre).wheel_frequency_response([1.0], ["fy_fl"], V)
    with pytest.raises(ValueError, match="needs lateral"):
        RideModel(p, tyre).linearised_for_road(V, Roughness("B", length=100))


# ---------------------------------------------------------------- the lateral options ---
def test_gyroscopic_coupling_is_the_wheels_spin_momentum(sedan_tyre):
    """The coupling is vehicle.derived's wheel-spin gyroscope (sum I_w / R_e, the roll
    gradient's term, written independently) times the speed; it is skew-symmetric (does no
    work) and a left turn's yaw rate rolls the car to positive roll (out of the turn)."""
    from vehicle.derived import derive

    p, tyre = sedan_tyre
    m = RideModel(p, tyre, lateral=True, yaw=True, gyroscopic=True)
    H = derive(p, tyre).roll_gradient_terms.wheel_spin_gyroscopic * V
    G = m.velocity_matrix(V) - m.velocity_matrix(0.0)
    assert G[2, 8] == pytest.approx(-H, rel=1e-9) and G[8, 2] == pytest.approx(H, rel=1e-9)
    assert np.allclose(G, -G.T) and np.count_nonzero(G) == 2
    q_roll = -G[2] @ np.eye(m.n)[8] * 0.1         # generalised roll force at r = 0.1 rad/s
    assert q_roll > 0
    assert np.allclose(m.velocity_matrix(V), m.C + G)
    assert np.allclose(RideModel(p, tyre, lateral=True, yaw=True).velocity_matrix(V), m.C)


def test_crossfall_normal_and_tyre_forces_cancel_in_roll(sedan_tyre):
    """Over long anti-phase waves the tilted normal forces and the lateral tyre forces that
    hold the car against them act at the same points (the contact points, at ground level:
    vehicle.contact applies F_z n at P below the upright wheel's centre), so their roll
    moments cancel and the body rolls as the model without either (gravity only). Were the
    normal's tilt through the wheel centres, the car would roll further by about
    z_wc W / K_roll: +5 % on the sedan."""
    p, tyre = sedan_tyre
    rough = Roughness(gd0=1e-4, road_class=None, coherence="anti_phase", length=500)
    f = [0.01]
    vertical = RideModel(p, tyre, gravity=True, unsprung_inertia=True)
    ref = vertical.road_frequency_response(f, ["roll"], V, rough)[0, 0]
    for kw in ({}, {"yaw": True, "driver_preview": 10.0}):
        full = RideModel(p, tyre, gravity=True, unsprung_inertia=True, lateral=True,
                         crossfall=True, **kw)
        got = full.road_frequency_response(f, ["roll"], V, rough)[0, 0]
        assert abs(got) == pytest.approx(abs(ref), rel=2e-3), kw
    # the same tilted normal through the wheel centres (lever h - z_wc): 4-6 % more roll
    centre = RideModel(p, tyre, gravity=True, unsprung_inertia=True, lateral=True,
                       crossfall=True)
    for i in range(4):
        j = i // 2
        k = centre.static_load[i] / centre.track[j] * centre.wheel_centre_height[i]
        centre.Bu[2, 2 * j] += k
        centre.Bu[2, 2 * j + 1] -= k
    wrong = centre.road_frequency_response(f, ["roll"], V, rough)[0, 0]
    assert 1.04 < abs(wrong) / abs(ref) < 1.06


def test_camber_thrust_of_the_tyres(sedan_tyre):
    """camber_gains in the kernel's camber convention (asin(a . n), a the upright's y
    axis: a wheel leaning to the right has gamma > 0 on either side): the Magic Formula
    tyre pushes towards the lean (Fy < 0, the same on both sides), linear to 2 % up to 0.02
    rad; the Fiala and linear tyres have no camber terms (docs/fiala.md), so the option
    changes nothing on the Fiala sedan."""
    from vehicle.analytic.ride import camber_gains
    from vehicle.params import load_preset
    from vehicle.tyres import make_tyre

    p, tyre = sedan_tyre
    mf = make_tyre(load_preset("sedan", {"tyre.model": "magic_formula"}))
    fz = 3000.0
    for side in (1, -1):
        c, m = camber_gains(mf, fz, side)
        assert c < -1e3, side
        f0, f1 = (np.atleast_2d(mf.forces(fz, 0.0, 0.0, g, 20.0, 1.0, side))[0, 1]
                  for g in (0.0, 0.02))
        assert f1 - f0 == pytest.approx(0.02 * c, rel=0.02)
    assert camber_gains(mf, fz, 1) == pytest.approx(camber_gains(mf, fz, -1), rel=1e-9)
    assert camber_gains(tyre, fz) == (0.0, 0.0)
    on = RideModel(p, tyre, lateral=True, yaw=True, camber=True)
    off = RideModel(p, tyre, lateral=True, yaw=True)
    assert np.array_equal(on.K, off.K) and np.array_equal(on.Bu, off.Bu)


def test_aligning_moment_acts_behind_the_contact_point(sedan_tyre):
    """The lateral forces' yaw lever is x_i - t, t the Fiala tyre's pneumatic trail at zero
    slip: width / 3 (docs/fiala.md: Mz = (w / 3) C tan(alpha) in the linear range); the
    slip velocity still at x_i."""
    p, tyre = sedan_tyre
    m = RideModel(p, tyre, lateral=True, yaw=True, aligning=True)
    t = p["tyre.fiala.width"] / 3
    assert m.pneumatic_trail == pytest.approx(np.full(4, t), rel=2e-3)
    assert np.allclose(m.G_force[8], m.x - m.pneumatic_trail)
    assert np.allclose(m.G[8], m.x)
    assert np.allclose(RideModel(p, tyre, lateral=True, yaw=True).G_force, m.G)


def test_steering_lag_is_the_mujoco_cars_steer_servo(sedan_tyre):
    """The steered corner's inertia about its hinge is the compiled car's mass-matrix
    diagonal (mj_fullM), and a hinge of that inertia held by the car's steer servo
    (vehicle.build.steer_servo, the car's implicitfast integrator and 1 ms step), driven
    by a sine command in MuJoCo itself, follows J d'' = kp (c - d) - kv d' (the model's
    omega, zeta) within 0.5 % and 0.1 deg from 0.5 to 5 Hz; its low-frequency lag is
    kv / kp = 9 ms."""
    import mujoco

    from vehicle import names
    from vehicle.analytic.ride import steered_inertia, steering_servo_dynamics
    from vehicle.build import CarSpec, build_scene, compile_scene, steer_servo

    p, tyre = sedan_tyre
    m = compile_scene(build_scene([CarSpec(p, tyre, "car")], Road())[0])
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    M = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, M)
    J = steered_inertia(p)
    for c in ("fl", "fr"):
        dof = m.jnt_dofadr[m.joint(names.full("car", c, names.STEER_JOINT)).id]
        assert M[dof, dof] == pytest.approx(J, rel=1e-9), c
    kp, kv = p["steering.stiffness"], p["steering.damping"]
    _, gain, bias = steer_servo(kp, kv)
    w0, zeta = steering_servo_dynamics(p)
    hinge = mujoco.MjModel.from_xml_string(
        f"<mujoco><option timestep='{m.opt.timestep}' integrator='implicitfast' "
        "gravity='0 0 0'/><worldbody><body><joint name='h' type='hinge' axis='0 0 1'/>"
        f"<inertial pos='0 0 0' mass='10' diaginertia='{J} {J} {J}'/></body></worldbody>"
        f"<actuator><general joint='h' gainprm='{gain}' biastype='affine' "
        f"biasprm='{bias[0]} {bias[1]} {bias[2]}'/></actuator></mujoco>")
    for f in (0.5, 2.0, 5.0):
        w = 2 * math.pi * f
        dh = mujoco.MjData(hinge)
        t, q = [], []
        while dh.time < 10 / f:
            dh.ctrl[0] = 1e-3 * math.cos(w * dh.time)
            mujoco.mj_step(hinge, dh)
            t.append(dh.time)
            q.append(dh.qpos[0])
        t, q = np.array(t), np.array(q)
        last = t > 5 / f
        got = _fit(t[last], q[last], w) / 1e-3
        s = 1j * w
        expected = w0 ** 2 / (s * s + 2 * zeta * w0 * s + w0 ** 2)
        assert abs(got) == pytest.approx(abs(expected), rel=5e-3), f
        assert abs(np.degrees(np.angle(got / expected))) < 0.1, f
    assert 2 * zeta / w0 == pytest.approx(kv / kp, rel=1e-9)
    assert kv / kp == pytest.approx(9e-3, rel=0.02)


def test_linearised_driver_is_the_path_follower(sedan_tyre):
    """vehicle.drivers.PathFollower itself (pure pursuit on the line y = 0, its default
    preview max(5 m, 0.6 s V)), given a small constant-velocity perturbation observed one
    sample T before the command's instant, against the model's command row (steer_command)
    at that instant with the Pade state settled: within 0.5 % of the command. Its course
    term -V psi / V is one sample old (the model's -g T psi'): leaving that out misses a
    yaw rate's command by 6 %."""
    from vehicle.drivers import PathFollower, Polyline

    p, tyre = sedan_tyre
    D, T = max(5.0, 0.6 * V), 0.005
    m = RideModel(p, tyre, lateral=True, yaw=True, driver_preview=D, steering_lag=True,
                  driver_sample=T)
    A, _ = m.state_space(V)
    ns, n = A.shape[0], m.n
    row = m.steer_command_row(V, ns)
    dq, dv = m.driver_steer_terms(V)
    g_t = -dq[7] * D * T
    m_tot = p.sprung_mass + float(np.sum(m.mu))
    zc = m.wheel_centre_height - p.cg_height
    rng = np.random.default_rng(3)
    for k in range(5):
        q, v = np.zeros(n), np.zeros(n)
        if k:
            q[7], q[8] = rng.normal(0, 0.02), rng.normal(0, 2e-3)
            v[7], v[2] = rng.normal(0, 0.05), rng.normal(0, 0.02)
        v[8] = rng.normal(0, 0.01)
        # what the follower observes at t: the sprung CG's position and heading, the whole
        # car's velocity in the heading frame (vehicle.simulate.Simulation.observations)
        vy_cg = v[7] - float(np.sum(m.mu * zc)) / m_tot * v[2] \
            + float(np.sum(m.mu * m.x)) / m_tot * v[8]
        c, s_ = math.cos(q[8]), math.sin(q[8])
        obs = {"t": 0.0, "x": 0.0, "y": q[7], "yaw": q[8], "yaw_rate": v[8],
               "vx": c * V + s_ * vy_cg, "vy": -s_ * V + c * vy_cg}
        follower = PathFollower.for_vehicle(p, Polyline([-10.0, 1e6], [0.0, 0.0]), tyre)
        got = follower.steer(T, obs)
        X = np.zeros(ns)
        X[:n] = q + T * v                       # the positions at the command's instant
        X[m.nq:m.nq + n] = v
        w_dv = dv.copy()
        w_dv[8] -= g_t / 2
        X[ns - m.steer_states] = w_dv @ v       # the Pade state settled
        assert row @ X == pytest.approx(got, rel=5e-3)
        if not k:       # a yaw rate alone: the one-sample-old course term is 6 % of it
            assert abs(dq @ X[:n] + dv @ v - got) > 0.04 * abs(got)


def test_implicit_damping_adds_half_a_step_of_inertia(sedan_tyre):
    """MuJoCo itself: a slide of the sedan's unsprung mass on a spring of its tyre rate,
    damped by a joint damper of its front wheel rate (implicitfast at the car's 1 ms),
    driven by a sine force at 8-20 Hz, moves as the continuous oscillator of mass
    m + c h / 2 (RideModel's integrator_step) within 0.3 % and 0.3 deg (measured 0.2 %,
    0.02 deg), where the plain mass is off by 1.3-2.6 % and 0.8-1.9 deg; and its recorded
    velocity lags the derivative of its
    recorded position by half a step (the ride study's seat acceleration)."""
    import mujoco

    p, tyre = sedan_tyre
    model = RideModel(p, tyre)
    mass, k, c, h = float(model.mu[0]), model.kt, float(model.c[0]), 1e-3
    assert RideModel(p, tyre, integrator_step=h).M[3, 3] - model.M[3, 3] == pytest.approx(
        0.5 * h * (c - model.ct))
    slide = mujoco.MjModel.from_xml_string(
        f"<mujoco><option timestep='{h}' integrator='implicitfast' gravity='0 0 0'/>"
        "<worldbody><body><joint name='s' type='slide' axis='0 0 1' "
        f"stiffness='{k}' damping='{c}'/><inertial pos='0 0 0' mass='{mass}' "
        "diaginertia='1 1 1'/></body></worldbody></mujoco>")
    worst_plain = 0.0
    for f in (8.0, 14.0, 20.0):
        w = 2 * math.pi * f
        d = mujoco.MjData(slide)
        t, q, v = [], [], []
        while d.time < 40 / f:
            d.qfrc_applied[0] = 100.0 * math.cos(w * d.time)
            mujoco.mj_step(slide, d)
            t.append(d.time)
            q.append(d.qpos[0])
            v.append(d.qvel[0])
        t, q, v = np.array(t), np.array(q), np.array(v)
        last = t > 20 / f
        # a central difference: q_k+1 - 2 q_k + q_k-1 = h^2 a(q_k, F(t_k)), q_k at t_k
        got = _fit(t[last], q[last], w) / 100.0
        for m_eff, tol in ((mass + c * h / 2, 3e-3), (mass, None)):
            expected = 1.0 / (k - m_eff * w * w + 1j * w * c)
            if tol is None:
                worst_plain = max(worst_plain, abs(abs(got) / abs(expected) - 1))
                continue
            assert abs(got) == pytest.approx(abs(expected), rel=tol), f
            assert abs(np.degrees(np.angle(got / expected))) < 0.3, f
        lag = np.angle(_fit(t[last], v[last], w) / (1j * w * _fit(t[last], q[last], w)))
        assert lag == pytest.approx(-w * h / 2, abs=0.05 * w * h / 2), f
    assert worst_plain > 0.02


@pytest.mark.parametrize("sigma", [0.004, 0.02])
def test_equivalent_lateral_gains_against_the_fiala_closed_form(sedan_tyre, sigma):
    """Gaussian statistical linearisation of the Fiala curves in their sliding-free range
    (docs/fiala.md with mu_s = 1: Fy = -C s (1 - x + x^2/3), Mz = (w/3) C s (1 - x)^3,
    x = C|s| / (3 Fz)) against the moments of a Gaussian s: E|s|^3 = 2 sqrt(2/pi) s^3,
    E s^4 = 3 s^4, E|s|^5 = 8 sqrt(2/pi) s^5 (sliding at |s| > 3 Fz / C = 0.18, 9 sigma
    away). The linear tyre, linear in the angle, keeps its trail and has C (1 - sigma^2):
    E[s atan(s)] = sigma^2 - sigma^4 + O(sigma^6)."""
    from vehicle.analytic.ride import equivalent_lateral_gains
    from vehicle.params import load_preset
    from vehicle.tyres import make_tyre

    p, tyre = sedan_tyre
    fiala = make_tyre(load_preset("sedan", {"tyre.fiala.umin": 1.0, "tyre.fiala.umax": 1.0}))
    C, w, F = p["tyre.fiala.calpha"], p["tyre.fiala.width"], 3000.0
    k = math.sqrt(2 / math.pi)
    c_eq = C - C ** 2 / (3 * F) * 2 * k * sigma + C ** 3 / (27 * F ** 2) * 3 * sigma ** 2
    km = w / 3 * (C - C ** 2 / F * 2 * k * sigma + C ** 3 / (3 * F ** 2) * 3 * sigma ** 2
                  - C ** 4 / (27 * F ** 3) * 8 * k * sigma ** 3)
    got_c, got_t = equivalent_lateral_gains(fiala, F, sigma)
    assert got_c == pytest.approx(c_eq, rel=2e-3)
    assert got_t == pytest.approx(km / c_eq, rel=2e-3)
    assert got_c < C and got_t < w / 3
    from vehicle.tyres.fiala import LinearTyre

    lin = LinearTyre(unloaded_radius=0.3, width=0.2, vertical_stiffness=2e5,
                     vertical_damping=100.0, cslip=8e4, calpha=C, trail=0.05)
    assert equivalent_lateral_gains(lin, F, sigma) == pytest.approx(
        (C * (1 - sigma ** 2), 0.05), rel=1e-6)


def test_linearised_for_road_is_a_fixed_point(sedan_tyre):
    """The slip r.m.s. the model settles on is its own closed-form r.m.s. lateral force
    over the road divided by the equivalent stiffness; a road that excites no lateral
    motion (in phase, symmetric car) leaves the zero-slip tyre."""
    p, tyre = sedan_tyre
    base = RideModel(p, tyre, gravity=True, lateral=True, yaw=True, crossfall=True,
                     gyroscopic=True, aligning=True, driver_preview=10.0)
    anti = Roughness(gd0=256e-6, road_class=None, coherence="anti_phase", length=500,
                     n_min=0.3 / V, n_max=60 / V, track=p.front.track)
    m = base.linearised_for_road(V, anti)
    rms = m.rms_over_road([f"fy_{c}" for c in CORNERS], V, anti)
    fy = np.array([rms[f"fy_{c}"] for c in CORNERS])
    assert m.slip_rms == pytest.approx(fy / m.cornering_stiffness, rel=2e-3)
    assert np.all(m.cornering_stiffness < base.cornering_stiffness)
    assert np.all(m.slip_rms > 1e-3)
    inphase = Roughness(gd0=256e-6, road_class=None, coherence="in_phase", length=500,
                        n_min=0.3 / V, n_max=60 / V, track=p.front.track)
    m0 = base.linearised_for_road(V, inphase)
    assert np.allclose(m0.cornering_stiffness, base.cornering_stiffness)


def test_ride_metric_on_known_signals(sedan_tyre):
    """vehicle.manoeuvres.ride on synthetic channels: a 4 Hz vertical sine of the body,
    tyre loads and travels with known r.m.s. (ISO 2631-1 Wk gain from vehicle.comfort)."""
    from vehicle.manoeuvres import ride as ride_metric
    from vehicle.results import Result

    p, _ = sedan_tyre
    dt, f, amp = 0.002, 4.0, 2e-3
    t = np.arange(0.0, 30.0, dt)
    w = 2 * math.pi * f
    s = np.sin(w * t)
    ch = {"time": t, "x": 20.0 * t, "vx": np.full_like(t, 20.0), "z": 0.6 + amp * s,
          "yaw": 0 * t, "pitch": 0 * t, "roll": 0 * t}
    for i, c in enumerate(CORNERS):
        ch[f"fz_{c}"] = 3000.0 + (100.0 + 10 * i) * s
        ch[f"travel_{c}"] = 0.004 * s
    out = ride_metric.evaluate(Result(channels=ch, meta={"vehicle": p.raw}), x_from=100.0,
                               x_to=500.0)
    a_w = abs(comfort.response(f, "Wk")) * amp * w * w / math.sqrt(2)
    assert out["seat_a_w_m_per_s2"] == pytest.approx(a_w, rel=0.01)
    assert out["seat_vdv_m_per_s1_75"] == pytest.approx(
        (3 / 8 * (math.sqrt(2) * a_w) ** 4 * out["duration_s"]) ** 0.25, rel=0.01)
    assert out["dynamic_load_ratio_fl"] == pytest.approx(100 / math.sqrt(2) / 3000, rel=1e-3)
    assert out["dynamic_load_ratio_max"] == pytest.approx(130 / math.sqrt(2) / 3000, rel=1e-3)
    assert out["travel_rms_rl_mm"] == pytest.approx(4 / math.sqrt(2), rel=1e-3)
    assert out["wheel_lift"] == []
    with pytest.raises(ValueError, match="does not cover"):
        ride_metric.evaluate(Result(channels=ch, meta={"vehicle": p.raw}), x_from=1e4)

"""The planar model's options (docs/planar_model.md), each alone against a closed form:
tyres in series, the unsprung masses' path, the roll degree of freedom, tyre relaxation and
carcass damping; the configurations; the one source of the equations (the Python-tyre path
gives the compiled numbers); bad option combinations.

Signs: vehicle.conventions (ISO 8855: a left turn gives positive yaw rate, ay and roll).
"""
from __future__ import annotations

import numpy as np
import pytest

from vehicle.analytic.planar import CONFIGURATIONS, PlanarModel, simulate_cases
from vehicle.conventions import CORNERS, GRAVITY
from vehicle.derived import UPRIGHT_INERTIA, WHEEL_TRANSVERSE_INERTIA
from vehicle.params import load_preset
from vehicle.tyres.fiala import LinearTyre

from tyre_doubles import NumpyLinearRelaxed

SERIES_BODY = {"roll_stiffness": "with_tyres", "unsprung_path": "body"}


@pytest.fixture(scope="module")
def sedan():
    return load_preset("sedan")


def ramp(delta, t0=0.2, rate=0.1):
    return lambda t: np.minimum(np.maximum(np.asarray(t, float) - t0, 0.0) * rate, delta)


def axle_moments(c, p, k=-1):
    """Per-axle transfer moments (right minus left load) t / 2 of channel dict c [N m]."""
    return ((c["fz_fr"][k] - c["fz_fl"][k]) * p.front.track / 2,
            (c["fz_rr"][k] - c["fz_rl"][k]) * p.rear.track / 2)


def spin_momentum(model, c, k=-1):
    """sum I_spin omega [N m s], the wheels free-rolling at their static radius (the
    prescribed-speed mode's rule, docs/planar_model.md section 4), from the recorded spins
    at the recorded loads (R_e = R0 - Fz / (3 k_z))."""
    r0, kz = model.tyre.unloaded_radius, model.tyre.vertical_stiffness
    out = 0.0
    for w in CORNERS:
        axle, ad = ((model.params.front, model.derived.front) if w[0] == "f" else
                    (model.params.rear, model.derived.rear))
        v_wheel = c[f"omega_{w}"][k] * (r0 - c[f"fz_{w}"][k] / (3 * kz))
        out += axle.wheel_spin_inertia * v_wheel / (r0 - ad.static_corner_load / (3 * kz))
    return out


def series(k1, k2):
    return k1 * k2 / (k1 + k2)


def tyre_roll_stiffness(p, axle):
    """k_t t^2 / 2 [N m/rad], from the tyre's vertical stiffness."""
    from vehicle.tyres import make_tyre

    return make_tyre(p).vertical_stiffness * axle.track ** 2 / 2


# --------------------------------------------------------------- quasi-static load transfer

def test_tyres_in_series_with_the_body_path_split_by_series_stiffness(sedan):
    """unsprung_path "body" + roll_stiffness "with_tyres" (the MuJoCo car's equivalent
    suspension): the whole moment m h ay goes through the springs and the tyres in series,
    so the front share is K_f,s / sum K_s with K_s = K K_t / (K + K_t) per axle, K = k_w t^2/2
    + k_bar t^2, K_t = k_t t^2 / 2 (hand formula, 1e-12); 0.627 for the sedan, against
    0.655 for the suspension alone. The axle path keeps Milliken's unsprung term."""
    p = sedan
    kf = p.front.spring_rate * p.front.track ** 2 / 2 + p.front.anti_roll_bar_rate * \
        p.front.track ** 2
    kr = p.rear.spring_rate * p.rear.track ** 2 / 2 + p.rear.anti_roll_bar_rate * \
        p.rear.track ** 2
    ksf, ksr = series(kf, tyre_roll_stiffness(p, p.front)), series(kr, tyre_roll_stiffness(
        p, p.rear))
    ay = 4.0
    shares = {}
    for label, kw in (("series_body", SERIES_BODY), ("suspension_body",
                                                       {"unsprung_path": "body"}),
                      ("series_axle", {"roll_stiffness": "with_tyres"})):
        mdl = PlanarModel(p, **kw)
        fz = mdl.wheel_loads(0.0, ay)
        mf = (fz[1] - fz[0]) * p.front.track / 2
        mr = (fz[3] - fz[2]) * p.rear.track / 2
        assert mf + mr == pytest.approx(mdl.mass * mdl.cg_height * ay, rel=1e-12)
        shares[label] = mf / (mf + mr)
    assert shares["series_body"] == pytest.approx(ksf / (ksf + ksr), rel=1e-12)
    assert shares["suspension_body"] == pytest.approx(kf / (kf + kr), rel=1e-12)
    assert 0.62 < shares["series_body"] < 0.63 < 0.65 < shares["suspension_body"] < 0.66
    mdl = PlanarModel(p, roll_stiffness="with_tyres")
    d = mdl.derived
    uf = 2 * p.front.unsprung_mass * d.front.wheel_centre_height
    expect = (ksf / (ksf + ksr) * p.sprung_mass * p.cg_height + uf) / (mdl.mass * mdl.cg_height)
    fz = mdl.wheel_loads(0.0, ay)
    assert (fz[1] - fz[0]) * p.front.track / 2 / (mdl.mass * mdl.cg_height * ay) == \
        pytest.approx(expect, rel=1e-12)


@pytest.mark.slow
def test_series_body_path_matches_the_mujoco_car_in_a_steady_turn(sedan):
    """The MuJoCo car (an independent multibody model) in a steady 20 m/s turn: its front
    share of the lateral transfer is the series-body split (0.1 %), and the planar model's
    roll degree of freedom gives its roll gradient (1 %; the sprung CG, uprights and the
    wheels' gyroscopic moment as in docs/planar_model.md section 4)."""
    from vehicle.drivers import Constant, Driver, SpeedPI, Steering, Step
    from vehicle.simulate import Simulation, make_car

    car = make_car("sedan", overrides={"tyre.transient": False})
    sim = Simulation(car)
    sim.reset(speeds=20.0)
    r = sim.run(6.0, Driver(Steering(Step(0.02, 0.2, rate=0.1)), SpeedPI(Constant(20.0))))
    last = slice(-100, None)
    mf = np.mean(r["fz_fr"][last] - r["fz_fl"][last]) * car.params.front.track / 2
    mr = np.mean(r["fz_rr"][last] - r["fz_rl"][last]) * car.params.rear.track / 2
    gradient_mj = np.mean(r["roll"][last]) / np.mean(r["ay"][last])
    mdl = PlanarModel(car.params, car.tyre, roll_dof=True, **SERIES_BODY)
    cf, cr = mdl.lateral_transfer
    assert mf / (mf + mr) == pytest.approx(cf * car.params.front.track / (
        cf * car.params.front.track + cr * car.params.rear.track), rel=1e-3)
    pl = mdl.simulate(8.0, 1e-3, steer=ramp(0.02), speed=20.0, output_every=100).case(0)
    assert pl["roll"][-1] / pl["ay"][-1] == pytest.approx(gradient_mj, rel=0.01)
    assert 0.011 < gradient_mj < 0.0125


# ------------------------------------------------------------------ roll degree of freedom

@pytest.mark.parametrize("kw", [{}, SERIES_BODY], ids=["rigid_tyres_axle", "series_body"])
def test_roll_dof_steady_state_closed_form(sedan, kw):
    """Steady turn with the roll degree of freedom: phi = (e ay + H r) / (sum K_eff - e g)
    with e the rolling masses' first moment, H = sum I_spin omega the wheels' spin momentum,
    K_eff the suspension (or series) roll stiffness (1e-6); each axle's transfer moment is
    K_eff phi plus its direct unsprung term; the total load stays the weight; ay = V r."""
    p = sedan
    mdl = PlanarModel(p, roll_dof=True, **kw)
    d = mdl.derived
    c = mdl.simulate(8.0, 1e-3, steer=ramp(0.02), speed=20.0, output_every=50).case(0)
    ay, r, phi = c["ay"][-1], c["yaw_rate"][-1], c["roll"][-1]
    assert ay > 2.0 and phi > 0.0 and abs(c["roll_rate"][-1]) < 1e-9
    assert ay == pytest.approx(20.0 * r, rel=1e-6)
    body = kw.get("unsprung_path") == "body"
    e = p.sprung_mass * p.cg_height
    if body:
        e += sum(2 * ax.unsprung_mass * ad.wheel_centre_height
                 for ax, ad in ((p.front, d.front), (p.rear, d.rear)))
    keff = []
    for ax, ad in ((p.front, d.front), (p.rear, d.rear)):
        k = ad.roll_stiffness
        keff.append(series(k, tyre_roll_stiffness(p, ax)) if body else k)
    h = spin_momentum(mdl, c)
    assert phi == pytest.approx((e * ay + h * r) / (sum(keff) - e * GRAVITY), rel=1e-6)
    mf, mr = axle_moments(c, p)
    direct = (0.0, 0.0) if body else tuple(2 * ax.unsprung_mass * ad.wheel_centre_height
                                           for ax, ad in ((p.front, d.front), (p.rear, d.rear)))
    assert mf == pytest.approx(keff[0] * phi + direct[0] * ay, rel=1e-6)
    assert mr == pytest.approx(keff[1] * phi + direct[1] * ay, rel=1e-6)
    total = sum(c[f"fz_{w}"] for w in CORNERS)
    np.testing.assert_allclose(total, mdl.mass * GRAVITY, rtol=1e-12)


@pytest.mark.parametrize("preset", ["sedan", "compact", "van"])
def test_dynamic_steady_roll_gradient_is_derived_full_figure(preset):
    """The "dynamic" configuration in a steady turn rolls by vehicle.derived's full roll
    gradient (tyres in series, unsprung masses on the slides, wheel-spin gyroscope; written
    independently there and tested against the MuJoCo car's ISO 4138 run) to 1e-5, for
    every shipped preset."""
    p = load_preset(preset, {"tyre.transient": False})
    mdl = PlanarModel.configured(p)
    c = mdl.simulate(8.0, 1e-3, steer=ramp(0.015), speed=20.0, output_every=100).case(0)
    assert c["ay"][-1] > 1.0
    assert c["roll"][-1] / c["ay"][-1] == pytest.approx(mdl.derived.roll_gradient_full,
                                                        rel=1e-5)


def test_roll_dof_transient_loads_follow_springs_and_dampers(sedan):
    """Rigid tyres, axle path: at every sample each axle's transfer moment is
    K phi + C phi' + 2 m_u z_w a_G (the suspension's spring and damper roll moments, with
    C = c t^2 / 2 from the corner dampers), not m h ay; the rolling mass's lateral motion
    makes ay (the tyre forces over the mass) differ from a_G = ay + (e/m) phi''."""
    p = sedan
    mdl = PlanarModel(p, roll_dof=True)
    d = mdl.derived
    step = lambda t: np.where(np.asarray(t) > 0.2, 0.03, 0.0)  # noqa: E731
    c = mdl.simulate(1.5, 1e-3, steer=step, speed=25.0).case(0)
    e = p.sprung_mass * p.cg_height
    phidd = np.gradient(c["roll_rate"], 1e-3)
    a_g = c["ay"] + e / mdl.mass * phidd
    sel = slice(250, -5)    # after the step, away from the ends of the gradient
    for i, (ax, ad) in enumerate(((p.front, d.front), (p.rear, d.rear))):
        m_axle = axle_moments(c, p, slice(None))[i]
        expect = (ad.roll_stiffness * c["roll"] + ax.damping * ax.track ** 2 / 2 * c["roll_rate"]
                  + 2 * ax.unsprung_mass * ad.wheel_centre_height * a_g)
        np.testing.assert_allclose(m_axle[sel], expect[sel], rtol=0, atol=2e-3 * np.max(
            np.abs(expect)))
    # the dampers carry a visible share while the body rolls in (not quasi-static)
    damper = p.front.damping * p.front.track ** 2 / 2 * np.max(c["roll_rate"])
    assert damper > 0.1 * np.max(np.abs(axle_moments(c, p, slice(None))[0]))


def test_roll_dof_lags_lateral_acceleration(sedan):
    """A steer step: a quasi-static law puts the body at the steady roll angle of the present
    ay at every instant; the roll degree of freedom (2.5 Hz, damping ratio ~0.46 for the
    sedan) lags it -- when ay has reached half its final value the roll angle is below 46 %
    of its own, phi / (gradient ay) dips below 0.8 -- and then overshoots more than ay does.
    The quasi-static model records no roll."""
    step = lambda t: np.where(np.asarray(t) > 0.2, 0.03, 0.0)  # noqa: E731
    c = PlanarModel(sedan, roll_dof=True, **SERIES_BODY).simulate(
        3.0, 1e-3, steer=step, speed=25.0).case(0)
    ay, phi = c["ay"], c["roll"]
    half = np.argmax(ay > 0.5 * ay[-1])
    assert phi[half] < 0.46 * phi[-1]
    after = c["time"] > 0.3
    gradient = phi[-1] / ay[-1]
    assert np.min(phi[after] / (gradient * ay[after])) < 0.8
    assert np.max(phi) / phi[-1] > np.max(ay) / ay[-1] > 1.0
    q = PlanarModel(sedan).simulate(3.0, 1e-3, steer=step, speed=25.0).case(0)
    assert np.all(q["roll"] == 0.0) and np.all(q["roll_rate"] == 0.0)


# ------------------------------------------------------------------------- tyre relaxation

def _harmonic(t, x, f):
    """Amplitude and phase [rad] of the f [Hz] component of x(t) (least squares)."""
    w = 2 * np.pi * f
    a = np.column_stack([np.sin(w * t), np.cos(w * t), np.ones_like(t)])
    s, c, _ = np.linalg.lstsq(a, x, rcond=None)[0]
    return np.hypot(s, c), np.arctan2(c, s)


@pytest.mark.parametrize("zeta", [0.0, 0.3])
def test_relaxation_lag_is_sigma_over_v_and_the_carcass_lead(sedan, zeta):
    """Relaxation (linear tyre), a 1 Hz steer sine at 20 m/s: at each wheel the slip the
    tyre sees, tan(alpha_e) = u_y / sigma + (c / C) u_y', follows the steady slip
    tan(alpha) = V_y / V_x through (1 + i w c sigma / C) / (1 + i w tau), tau = sigma / V_x
    (sigma = 0.45 m, C the cornering stiffness, c = 2 zeta sqrt(C / sigma m_corner) the
    Kelvin-Voigt carcass damper): without damping a lag atan(w tau) and an amplitude
    1 / sqrt(1 + (w tau)^2), with zeta = 0.3 the damper's lead atan(w c sigma / C) on top
    (phase within 1 %, amplitude within 0.5 %)."""
    f = sedan.raw["tyre"]["fiala"]
    lin = LinearTyre(unloaded_radius=f["unloaded_radius"], width=f["width"],
                     vertical_stiffness=f["vertical_stiffness"],
                     vertical_damping=f["vertical_damping"], cslip=f["cslip"],
                     calpha=f["calpha"], relaxation_length_alpha=0.45)
    v, freq = 20.0, 1.0
    mdl = PlanarModel(sedan, lin, relaxation=True, carcass_damping_ratio=zeta)
    steer = lambda t: 0.01 * np.sin(2 * np.pi * freq * np.asarray(t))  # noqa: E731
    c = mdl.simulate(6.0, 1e-3, steer=steer, speed=v).case(0)
    sel = c["time"] >= 3.0
    t = c["time"][sel]
    w_f = 2 * np.pi * freq
    for w, (x, y), fz0 in zip(("fl", "rl"), ((mdl.a, mdl.params.front.track / 2),
                                             (-mdl.b, mdl.params.rear.track / 2)),
                              (mdl.derived.front.static_corner_load,
                               mdl.derived.rear.static_corner_load)):
        d = c[f"steer_{w}"]
        u = c["vx"] - y * c["yaw_rate"]
        vv = c["vy"] + x * c["yaw_rate"]
        vxw = np.cos(d) * u + np.sin(d) * vv
        vyw = np.cos(d) * vv - np.sin(d) * u
        a_ss, p_ss = _harmonic(t, (vyw / vxw)[sel], freq)
        a_tr, p_tr = _harmonic(t, np.tan(c[f"alpha_{w}"])[sel], freq)
        tau = 0.45 / np.mean(vxw[sel])
        lead = 2 * zeta * np.sqrt(f["calpha"] / 0.45 * fz0 / GRAVITY) * 0.45 / f["calpha"]
        h = (1 + 1j * w_f * lead) / (1 + 1j * w_f * tau)
        assert p_tr - p_ss == pytest.approx(np.angle(h), rel=0.01), w
        assert a_tr / a_ss == pytest.approx(abs(h), rel=0.005), w
        if zeta > 0:
            assert np.angle(h) > 0.0   # the damper's lead beats the relaxation lag here
    # steady state: the transient slip settles on the steady one
    s = mdl.simulate(4.0, 1e-3, steer=0.01, speed=v).case(0)
    r0 = PlanarModel(sedan, lin).simulate(4.0, 1e-3, steer=0.01, speed=v).case(0)
    assert s["yaw_rate"][-1] == pytest.approx(r0["yaw_rate"][-1], rel=1e-6)


def test_carcass_damping_stays_within_the_tyre_friction_envelope(sedan):
    """The carcass damping enters the tyre as slip (as vehicle.contact): every recorded force
    is exactly the tyre's steady force at the recorded load and effective slip, so in a
    near-limit sine (Fiala, 0.08 rad at 25 m/s) no wheel ever exceeds the friction circle
    mu UMAX Fz, while the damping still leads: the yaw rate peaks earlier than with
    relaxation alone."""
    p = sedan
    mdl = PlanarModel(p, relaxation=True)
    assert mdl.carcass_damping_ratio == p["tyre.carcass_damping_ratio"] == 0.3
    steer = lambda t: 0.08 * np.sin(2 * np.pi * 0.5 * np.asarray(t))  # noqa: E731
    c = mdl.simulate(2.0, 1e-3, steer=steer, speed=25.0).case(0)
    umax = p.raw["tyre"]["fiala"]["umax"]
    tyre = mdl.tyre
    for w in CORNERS:
        f = tyre.forces(c[f"fz_{w}"], c[f"kappa_{w}"], c[f"alpha_{w}"],
                        np.zeros_like(c["time"]), np.full_like(c["time"], 25.0))
        np.testing.assert_allclose(c[f"fy_{w}"], f[:, 1], rtol=1e-12, atol=1e-9)
        assert np.all(np.hypot(c[f"fx_{w}"], c[f"fy_{w}"]) <= umax * c[f"fz_{w}"] * (1 + 1e-12))
    assert np.max(np.abs(c["ay"])) > 6.0          # near the limit
    small = lambda t: 0.02 * np.sin(2 * np.pi * np.asarray(t))  # noqa: E731
    damped = mdl.simulate(2.0, 1e-3, steer=small, speed=25.0).case(0)
    lag = PlanarModel(p, relaxation=True, carcass_damping_ratio=0.0).simulate(
        2.0, 1e-3, steer=small, speed=25.0).case(0)
    assert np.argmax(damped["yaw_rate"]) < np.argmax(lag["yaw_rate"])


# ---------------------------------------------------------- configurations and one source

def test_python_tyre_path_gives_the_compiled_numbers_with_every_option(sedan):
    """The same equations serve a user's Python tyre: the "dynamic" configuration (roll DOF,
    tyres in series, relaxation, carcass damping) in free mode with two cases gives the
    compiled path's numbers (1e-9), and the compiled path's vectorised run equals its
    single runs exactly."""
    f = sedan.raw["tyre"]["fiala"]
    lin = LinearTyre(unloaded_radius=f["unloaded_radius"], width=f["width"],
                     vertical_stiffness=f["vertical_stiffness"],
                     vertical_damping=f["vertical_damping"], cslip=f["cslip"],
                     calpha=f["calpha"], relaxation_length_kappa=0.3,
                     relaxation_length_alpha=0.45)
    py = NumpyLinearRelaxed(f["calpha"], f["cslip"], f["unloaded_radius"], f["vertical_stiffness"])
    steer = lambda t: 0.03 * np.sin(2 * np.pi * np.asarray(t))  # noqa: E731
    kw = dict(steer=[steer, 0.01], mode="free", v0=[20.0, 25.0], drive=[200.0, 0.0])
    a = PlanarModel.configured(sedan, lin, "dynamic").simulate(1.0, 2e-3, **kw)
    b = PlanarModel.configured(sedan, py, "dynamic").simulate(1.0, 2e-3, **kw)
    assert a.meta["backend"] == "compiled" and b.meta["backend"] == "numpy"
    assert np.max(np.abs(a["roll"])) > 0.01
    for name in ("yaw_rate", "ay", "roll", "vx", "fz_fl", "fy_rr", "alpha_fl", "kappa_rl",
                 "omega_rr"):
        np.testing.assert_allclose(b[name], a[name], rtol=1e-9, atol=1e-9, err_msg=name)
    one = PlanarModel.configured(sedan, lin, "dynamic").simulate(
        1.0, 2e-3, steer=0.01, mode="free", v0=25.0, drive=0.0)
    for name, v in one.case(0).items():
        assert np.array_equal(v, a.case(1)[name]), name


MIRROR = {"fl": "fr", "fr": "fl", "rl": "rr", "rr": "rl"}


def test_dynamic_configuration_mirrors_exactly(sedan):
    """Mirrored steer, mirrored outputs, bit for bit, with every option on."""
    mdl = PlanarModel.configured(sedan)
    steer = lambda t: 0.03 * np.sin(2 * np.pi * np.asarray(t))  # noqa: E731
    a = mdl.simulate(1.5, 1e-3, steer=steer, speed=25.0)
    b = mdl.simulate(1.5, 1e-3, steer=lambda t: -steer(t), speed=25.0)
    for name in ("ay", "yaw_rate", "vy", "roll", "roll_rate", "side_slip", "side_slip_cg"):
        assert np.array_equal(a[name], -b[name]), name
    for q, sign in (("fz", 1), ("fy", -1), ("alpha", -1)):
        for c in CORNERS:
            assert np.array_equal(a[f"{q}_{c}"], sign * b[f"{q}_{MIRROR[c]}"]), (q, c)
    # left turn first: positive ay, yaw rate and roll (right side down)
    k = np.argmax(np.abs(a["ay"][0]))
    assert a["ay"][0, k] * a["yaw_rate"][0, k] > 0 and a["ay"][0, k] * a["roll"][0, k] > 0


def test_configurations(sedan):
    """The seed model is the geometric law without roll or relaxation; "dynamic" follows the
    car's tyre.transient for relaxation; options override a configuration."""
    seed = PlanarModel.configured(sedan, configuration="seed")
    assert (seed.load_transfer, seed.roll_dof, seed.relaxation) == ("geometric", False, False)
    dyn = PlanarModel.configured(sedan)
    o = dyn.options()
    assert o["configuration"] == "dynamic" and o["roll_dof"] and o["relaxation"]
    assert o["unsprung_path"] == "body" and o["roll_stiffness"] == "with_tyres"
    steady = load_preset("sedan", {"tyre.transient": False})
    assert not PlanarModel.configured(steady).relaxation
    assert not PlanarModel.configured(sedan, relaxation=False).relaxation
    assert set(CONFIGURATIONS) == {"seed", "roll_stiffness", "dynamic"}


@pytest.mark.parametrize("kw, needle", [
    ({"load_transfer": "geometric", "roll_dof": True}, "load_transfer = 'roll_stiffness'"),
    ({"roll_dof": True, "roll_shift": True}, "roll_shift"),
    ({"unsprung_path": "body", "roll_centres": (0.1, 0.0)}, "roll_centres must be (0, 0)"),
    ({"carcass_damping_ratio": 0.2}, "needs relaxation = True"),
    ({"relaxation": True, "carcass_damping_ratio": -1.0}, "must be >= 0"),
    ({"relaxation": "yes"}, "use True, False or 'car'"),
    ({"unsprung_path": "wheel"}, "use 'axle' or 'body'"),
])
def test_bad_options_are_refused(sedan, kw, needle):
    with pytest.raises(ValueError, match=needle.replace("(", r"\(").replace(")", r"\)")):
        PlanarModel(sedan, **kw)
    with pytest.raises(ValueError, match="configuration = 'best'"):
        PlanarModel.configured(sedan, configuration="best")


def test_simulate_cases_mixes_configurations_case_by_case(sedan):
    """Cases of one run may use different configurations; each equals its own run."""
    models = [PlanarModel.configured(sedan, configuration=c) for c in CONFIGURATIONS]
    steer = lambda t: 0.02 * np.sin(2 * np.pi * np.asarray(t))  # noqa: E731
    many = simulate_cases(models, 1.0, 1e-3, steer=steer, speed=22.0)
    for i, mdl in enumerate(models):
        one = mdl.simulate(1.0, 1e-3, steer=steer, speed=22.0)
        assert np.array_equal(one["yaw_rate"][0], many["yaw_rate"][i])
    assert len(many.meta["options"]) == 3


def test_a_python_tyre_returning_the_wrong_shape_is_named(sedan):
    """A user's tyre whose forces() returns the wrong shape is refused with its class name
    and the shape it must return (nothing is half-written: the run raises)."""
    class ThreeColumns(NumpyLinearRelaxed):
        def forces(self, fz, kappa, alpha, gamma, vx, mu=1.0, side=1):
            return super().forces(fz, kappa, alpha, gamma, vx, mu, side)[:, :3]

    f = sedan.raw["tyre"]["fiala"]
    bad = ThreeColumns(f["calpha"], f["cslip"], f["unloaded_radius"], f["vertical_stiffness"])
    with pytest.raises(ValueError, match=r"ThreeColumns.forces returned shape \(4, 3\).*"
                                         r"\(4, 4\)"):
        PlanarModel(sedan, bad).simulate(0.01, 1e-3, steer=0.01, speed=20.0)

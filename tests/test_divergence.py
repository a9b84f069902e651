"""Instability is caught before MuJoCo resets, and a timestep the car cannot take is refused
(vehicle.stability, vehicle.contact "Plausibility", vehicle.simulate).

References: the closed-form stability limit of the scheme MuJoCo applies to a spring (explicit)
with a damper (implicit), w h < 2 zeta + 2 sqrt(zeta^2 + 1), checked on a one-joint MuJoCo
model; and experiments on the car itself just below and some way above the figure.
"""
from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from vehicle import stability
from vehicle.contact.layout import QVEL_LIMIT
from vehicle.drivers import cruise
from vehicle.simulate import Simulation, SimulationDiverged, make_car
from vehicle.stability import UnstableTimestep

STIFF = {"suspension.front.spring_rate": 1e7, "suspension.rear.spring_rate": 1e7}


def _one_joint(k, m, c, h):
    xml = f"""<mujoco><option timestep="{h}" integrator="implicitfast" gravity="0 0 0"/>
    <worldbody><body><joint type="slide" axis="1 0 0" stiffness="{k}" damping="{c}"/>
    <geom type="sphere" size="0.1" mass="{m}"/></body></worldbody></mujoco>"""
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    data.qpos[0] = 1e-3
    return model, data


@pytest.mark.parametrize("zeta", [0.0, 0.25, 1.0])
def test_mode_limit_closed_form_and_mujoco(zeta):
    k, m = 1e6, 1.0          # w = 1000 rad/s: limits of 2 to 5 ms
    w = math.sqrt(k / m)
    closed = (2 * zeta + 2 * math.sqrt(zeta ** 2 + 1)) / w
    h = stability._mode_limit(w, 2 * zeta * w, 0.0)
    assert h == pytest.approx(closed, rel=1e-6)
    # MuJoCo itself: the joint's spring explicit, its damper implicit
    for factor, grows in ((0.97, False), (1.05, True)):
        model, data = _one_joint(k, m, 2 * zeta * w * m, factor * closed)
        peak = 0.0
        for _ in range(400):
            mujoco.mj_step(model, data)
            peak = max(peak, abs(data.qpos[0]) if np.isfinite(data.qpos[0]) else math.inf)
        assert (peak > 1e-2) == grows, (factor, peak)


@pytest.fixture(scope="module")
def stiff_limit():
    return Simulation(make_car("sedan", overrides=STIFF)).stability().timestep_limit


def _stiff_run(h, duration=2.0, allow=False):
    sim = Simulation(make_car("sedan", overrides=STIFF), timestep=h)
    sim.reset(speeds=20.0)
    return sim.run(duration, cruise(20.0), output_dt=5 * h, allow_unstable_timestep=allow)


def test_stiff_springs_limit_confirmed_by_experiment(stiff_limit):
    # the wheel-hop modes on 1e7 N/m springs: about 100 Hz, explicit springs
    assert 2.5e-3 < stiff_limit < 4e-3
    r = _stiff_run(0.98 * stiff_limit)                    # just below: stable
    assert np.max(np.abs(r["heave"])) < 1e-3
    with pytest.raises(SimulationDiverged):               # 10 % above: it diverges
        _stiff_run(1.1 * stiff_limit, allow=True)


def test_stiff_springs_at_3_5_ms_are_refused(stiff_limit):
    """The issue's case: 1e7 N/m springs at a 3.5 ms step ran 0.175 s, exited 0 with 35 m
    of heave. Now the run is refused, naming the largest stable timestep."""
    assert stiff_limit < 3.5e-3
    with pytest.raises(UnstableTimestep) as exc:
        _stiff_run(3.5e-3, duration=0.175)
    assert f"{stiff_limit * 1000:.4g} ms" in str(exc.value)


def test_stiff_springs_divergence_caught_by_the_kernel():
    """Forced past the refusal: the kernel flags the first implausible value, the run stops
    with what, where and when, and the last plausible sample is plausible."""
    with pytest.raises(SimulationDiverged) as exc:
        _stiff_run(3.5e-3, duration=0.5, allow=True)
    e = exc.value
    assert e.quantity in ("tyre deflection [m]", "suspension travel [m]",
                          "joint rate [m/s or rad/s]")
    assert e.where.startswith("car") and abs(e.value) > abs(e.limit)
    assert 0.0 < e.time < 0.5 and f"{e.time:.4f}" in str(e)
    # the last plausible sample is within the kernel's bounds (every joint rate below
    # QVEL_LIMIT, 1000: the wheels spin at about 58 rad/s at 20 m/s), not at 1e7
    assert np.max(np.abs(e.state["qvel"])) < QVEL_LIMIT
    r = e.results[0]
    assert r["time"][-1] == pytest.approx(e.state["time"]) and r["time"][-1] < e.time
    assert np.max(np.abs(r["heave"])) < 0.05 and r.meta["diverged"]


def test_sedan_limit_is_the_spin_mode_and_confirmed_by_experiment():
    sim = Simulation(make_car("sedan"))
    st = sim.stability()
    assert "tyre spin" in st.limiting.label
    # the spin / carcass mode: R sqrt(C / (sigma I)) (vehicle.contact): about 21 Hz
    p = sim.cars[0].params
    r0 = p["tyre.fiala.unloaded_radius"]
    w = r0 * math.sqrt(p["tyre.fiala.cslip"] / (p["tyre.fiala.relaxation_length_kappa"]
                                                * p.rear.wheel_spin_inertia))
    assert st.limiting.frequency_hz == pytest.approx(w / (2 * math.pi), rel=0.02)
    limit = st.timestep_limit

    def chatter(h):
        s = Simulation(make_car("sedan"), timestep=h)
        v = 2.0          # the low-speed range's edge: the least damped speed
        s.reset(speeds=v)
        r = s.run(4.0, cruise(v), output_dt=h, allow_unstable_timestep=True)
        return float(np.std(r["fx_rl"][r["time"] > 2.0]))

    assert chatter(0.94 * limit) < 1.0                     # N
    assert chatter(1.05 * limit) > 100.0
    with pytest.raises(UnstableTimestep):
        Simulation(make_car("sedan"), timestep=1.05 * limit).run(0.1, cruise(2.0))


def test_vehicle_info_prints_both_figures(capsys):
    from vehicle.cli import main

    assert main(["info", "sedan"]) == 0
    out = capsys.readouterr().out
    st = Simulation(make_car("sedan")).stability()
    assert f"highest natural frequency {st.highest.frequency_hz:.1f} Hz" in out
    assert f"largest stable timestep {st.timestep_limit * 1000:.3g} ms" in out


def test_cli_divergence_is_one_line_and_keeps_the_plausible_run(tmp_path, capsys):
    """A 0.45 m step taken at 30 km/h on the single-point contact: the tyre would have to
    deflect by more than its radius (the rim through the road), which the kernel flags."""
    from vehicle.cli import main

    f = tmp_path / "step.toml"
    f.write_text("[scenario]\nname = 'step'\nduration = 3.0\n[road]\nfeatures = [{ type = "
                 "'step', x_start = 8.0, length = 1.0, height = 0.45 }]\n[initial]\n"
                 "speed_kmh = 30.0\n[driver]\nspeed_kmh = 30.0\n")
    out = tmp_path / "out"
    code = main(["run", str(f), "--out", str(out)])
    err = capsys.readouterr().err
    assert code != 0
    lines = [ln for ln in err.splitlines() if "error" in ln]
    assert len(lines) == 1 and "Traceback" not in err
    assert "tyre deflection" in lines[0] and "fl" in lines[0]
    import json

    info = json.loads((out / "diverged.json").read_text())
    assert info["quantity"] == "tyre deflection [m]" and info["value"] > info["limit"]
    from vehicle.results import Result

    r = Result.load(out)
    assert r["time"][-1] < info["time"]
    assert (out / "last_plausible_state.npz").exists()

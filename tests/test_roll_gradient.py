"""`vehicle info`'s roll gradients (vehicle.derived.roll_gradients) against the car.

The full figure (tyres in series with the suspension, the unsprung masses on the
body-fixed slides, the wheels' spin gyroscope) is the car's steady-state roll gradient; it
is tested against ISO 4138 constant-radius runs on the 40 m circle (the shipped scenario,
both directions) fitted over the standard's 1-4 m/s^2:

* sedan: within 2 % (measured +0.4 %; the figure is the linear, small-a_y gradient, and the
  car's roll stiffens a little towards 4 m/s^2 - terms of second order in the roll angle -
  so over 1-2 m/s^2 the agreement is closer, measured +0.1 %, asserted 1 %);
* the sedan without anti-roll bars (roll twice as compliant, so the second-order stiffening
  is larger): within 3 % over 1-4 m/s^2 (measured +1.8 %) and 1.5 % over 1-2 m/s^2
  (measured +0.6 %);
* the other shipped cars, compact and van: within 2 % over 1-4 m/s^2 (measured +0.3 % and
  +0.9 %) and 1 % over 1-2 m/s^2 (measured +0.03 % and +0.3 %);
* the suspension-only figure (sprung mass on springs and bars) misses by 20-31 %: it is
  labelled so and printed beside the full one.
"""
from __future__ import annotations

import json
import math

import pytest

from vehicle.derived import derive, roll_gradients
from vehicle.manoeuvres import iso4138
from vehicle.params import load_preset
from vehicle.scenario import load_scenario

NO_BAR = {"suspension.front.anti_roll_bar_rate": 0.0, "suspension.rear.anti_roll_bar_rate": 0.0}


@pytest.fixture(scope="module")
def iso_runs():
    """ISO 4138 on the 40 m circle up to about 4.2 m/s^2 (43 s of the speed ramp)."""
    out = {}
    for key, name, ov, preset in (("left", "iso4138_r40_left", None, "sedan"),
                                  ("right", "iso4138_r40_right", None, "sedan"),
                                  ("left_no_bar", "iso4138_r40_left", NO_BAR, "sedan"),
                                  ("compact", "iso4138_r40_left", None, "compact"),
                                  ("van", "iso4138_r40_left", None, "van")):
        sc = load_scenario(name).with_changes(duration=43.0, **{"vehicle.preset": preset})
        r = sc.run(ov)
        out[key] = {"d": derive(sc.vehicle(ov)),
                    "iso": iso4138.evaluate(r, scenario=sc),
                    "iso_low": iso4138.evaluate(r, scenario=sc, ay_min=1.0, ay_max=2.0),
                    "warnings": r.meta["mujoco_warnings"]}
    return out


@pytest.mark.slow
def test_full_roll_gradient_is_the_cars_iso4138_figure(iso_runs):
    for key, tol, tol_low in (("left", 0.02, 0.01), ("right", 0.02, 0.01),
                              ("left_no_bar", 0.03, 0.015), ("compact", 0.02, 0.01),
                              ("van", 0.02, 0.01)):
        run = iso_runs[key]
        assert run["warnings"] == {}
        full, measured = run["d"].roll_gradient_full, run["iso"]["roll_gradient"]
        assert full == pytest.approx(measured, rel=tol), key
        assert full == pytest.approx(run["iso_low"]["roll_gradient"], rel=tol_low), key
        # the suspension-only figure is not the car's (20-31 % low)
        assert run["d"].roll_gradient < 0.8 * measured, key
    # a mirrored run gives the same gradient (ISO 4138 reports both directions)
    assert iso_runs["right"]["iso"]["roll_gradient"] == pytest.approx(
        iso_runs["left"]["iso"]["roll_gradient"], rel=0.01)


def test_roll_gradient_terms_by_hand():
    """The sedan's two figures from its file's numbers, by hand (vehicle/presets/sedan.toml)."""
    g = 9.81
    ms, h, ixx = 965.7108098804363, 0.61373004, 207.26524557936952
    mu, iw, r0, kt = 31.8960913028392, 1.7, 0.344, 158294.1398119115
    L, a = 2.5789128, 1.1561957064
    tracks = (1.38684, 1.36398)
    springs, bars = (24453.137879749014, 19635.504745231297), (15000.0, 5000.0)
    loads = (ms * g * (L - a) / L / 2 + mu * g, ms * g * a / L / 2 + mu * g)  # per wheel
    k_susp, k_series, unsprung, gyro = 0.0, 0.0, 0.0, 0.0
    for t, ks, kb, fz in zip(tracks, springs, bars, loads):
        kphi = ks * t * t / 2 + kb * t * t
        ktyre = kt * t * t / 2
        k_susp += kphi
        k_series += kphi * ktyre / (kphi + ktyre)
        unsprung += 2 * mu * (r0 - fz / kt)
        gyro += 2 * iw / (r0 - fz / kt / 3)
    p = load_preset("sedan")
    d = derive(p)
    t = d.roll_gradient_terms
    assert t.sprung_moment_arm == pytest.approx(ms * h, rel=1e-9)
    assert t.unsprung_moment_arm == pytest.approx(unsprung, rel=1e-9)
    assert t.wheel_spin_gyroscopic == pytest.approx(gyro, rel=1e-9)
    assert t.roll_stiffness_with_tyres == pytest.approx(k_series, rel=1e-9)
    G = g * (ms * h + unsprung)
    assert d.roll_gradient_full == pytest.approx((ms * h + unsprung + gyro) / (k_series - G),
                                                 rel=1e-9)
    assert d.roll_gradient == pytest.approx(ms * h / (k_susp - ms * g * h), rel=1e-9)
    assert math.degrees(d.roll_gradient * g) == pytest.approx(4.49, abs=0.005)
    assert math.degrees(d.roll_gradient_full * g) == pytest.approx(6.57, abs=0.01)
    # rigid tyres, massless wheels: the full figure falls back to the suspension-only one
    rigid = load_preset("sedan", {"tyre.fiala.vertical_stiffness": 1e12,
                                  "suspension.front.unsprung_mass": 1e-6,
                                  "suspension.rear.unsprung_mass": 1e-6,
                                  "suspension.front.wheel_spin_inertia": 1e-9,
                                  "suspension.rear.wheel_spin_inertia": 1e-9})
    dr = derive(rigid)
    assert dr.roll_gradient_full == pytest.approx(dr.roll_gradient, rel=1e-5)
    assert ixx > 0  # (roll inertia plays no part in a steady gradient)


def test_linkage_axle_has_no_full_figure():
    p = load_preset("sedan", ['suspension.front.type="double_wishbone"'])
    d = derive(p)
    assert math.isnan(d.roll_gradient_full)
    assert d.as_dict()["roll_gradient_full"] is None
    ad = derive(load_preset("sedan"))
    rg = roll_gradients(load_preset("sedan"), ad.front, ad.rear, 0.344)
    assert rg.full == pytest.approx(ad.roll_gradient_full)


def test_info_prints_both_figures_labelled(capsys):
    from vehicle import cli

    d = derive(load_preset("sedan"))
    assert cli.main(["info", "sedan"]) == 0
    text = capsys.readouterr().out
    line = next(x for x in text.splitlines() if "roll gradient" in x)
    full = math.degrees(d.roll_gradient_full * 9.81)
    susp = math.degrees(d.roll_gradient * 9.81)
    assert f"{full:.2f} deg/g full" in line and f"{susp:.2f} deg/g suspension only" in line
    assert cli.main(["info", "sedan", "--json"]) == 0
    js = json.loads(capsys.readouterr().out)
    assert js["roll_gradient_full"] == pytest.approx(d.roll_gradient_full)
    assert js["roll_gradient"] == pytest.approx(d.roll_gradient)
    assert js["units"]["roll_gradient_full"] == js["units"]["roll_gradient"] == "rad/(m/s^2)"
    assert js["roll_gradient_terms"]["full"] == pytest.approx(d.roll_gradient_full)
    for key in js["roll_gradient_terms"]:
        assert key in js["units"]
    for key, value in js.items():
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            assert key in js["units"], key

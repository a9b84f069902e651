"""The car's set-up of a linkage axle from the corner's own closures (vehicle.linkage.setup,
vehicle.linkage.corner), held against the K&C rig (vehicle.linkage.rig, vehicle.linkage.kc)
that measures the car built with it, and against closed forms.

References: the rig's design point on the installed axle (an independent closure: two
corners, pads, carriers and their equalities), the vehicle file's wheel rate, the potential
energy of the corner's bodies (virtual work), and the rig's own steering closures. The car
builds no rig: checked in a fresh interpreter.
"""
from __future__ import annotations

import json
import subprocess
import sys
import warnings

import pytest

from vehicle.conventions import GRAVITY
from vehicle.linkage import kc, setup
from vehicle.linkage.build import SpringSetup
from vehicle.linkage.car import axle_setup
from vehicle.linkage.corner import Corner
from vehicle.linkage.rig import CARRIER_MASS, PAD_MASS, KCRig
from vehicle.params import load_preset
from vehicle.tyres import make_tyre

AXLES = {"sedan_dw_front": ({"suspension.front.type": "double_wishbone"}, 0),
         "sedan_mcpherson_front": ({"suspension.front.type": "mcpherson"}, 0),
         "sedan_dw_rear": ({"suspension.rear.type": "double_wishbone"}, 1)}


@pytest.fixture(scope="module")
def installed():
    """Per shipped hardpoint file: (params, tyre, axle index, car set-up, rig design point)."""
    out = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for name, (ov, axle) in AXLES.items():
            p = load_preset("sedan", ov)
            t = make_tyre(p)
            s = axle_setup(p, t, axle)
            out[name] = (p, t, axle, s, kc.design_point(KCRig(s.hp, p, t, s.spring)))
    return out


@pytest.mark.parametrize("name", AXLES)
def test_set_up_equals_the_rigs_figures(installed, name):
    """Travel-joint rate, steer ratio and motion ratio: the same central differences on two
    independent exact closures (tolerance 1e-8 relative: the closures stop at 1e-11 m over
    steps of 1e-3 m; measured <= 1.5e-9). The slope of the motion ratio: the rig's stencil is
    +-2h against the set-up's +-h, both O(h^2) (measured 1e-4 apart; 1e-3)."""
    p, t, axle, s, dp = installed[name]
    assert s.hp.name == name
    assert s.travel_rate == pytest.approx(dp["travel_joint_rate"], rel=1e-8)
    assert s.steer_per_tie_rod == pytest.approx(dp["steer_per_tie_rod"], rel=1e-8)
    mr, slope = setup.design_motion_ratio(s.hp)
    assert mr == pytest.approx(dp["motion_ratio"], rel=1e-8)
    assert slope == pytest.approx(dp["motion_ratio_slope"], rel=1e-3, abs=1e-5)
    assert dp["coil_rate"] == s.spring.coil_rate
    # what the post-run channels read (vehicle.post_channels): the same figures on the car
    assert s.motion_ratio == pytest.approx(dp["motion_ratio"], rel=1e-8)
    assert s.motion_ratio_slope == pytest.approx(dp["motion_ratio_slope"], rel=1e-3, abs=1e-5)
    assert s.spring_force == pytest.approx(dp["spring_force"], rel=1e-9)


@pytest.mark.parametrize("name", AXLES)
def test_the_rig_measures_the_wheel_rate_and_load_the_set_up_asked_for(installed, name):
    """On the rig (gravity off, the car's coil-over) the pad load at design is the spring's
    share of the static corner load and the wheel rate dF/ds is the vehicle file's
    ``spring_rate`` (k MR^2 + F_s dMR/ds). Tolerance 1e-5 relative: the rig's pad force is a
    least-squares balance and its rate a central difference (measured <= 1.2e-6)."""
    p, t, axle, s, dp = installed[name]
    assert dp["wheel_load"] == pytest.approx(s.spring_pad_load, rel=1e-5)
    assert dp["wheel_rate"] == pytest.approx(p.axles[axle].spring_rate, rel=1e-5)
    # the spring's load plus the linkage's own weight is the static corner load
    from vehicle.derived import derive

    d = derive(p, t)
    static = (d.front, d.rear)[axle].static_corner_load
    assert s.spring_pad_load + s.linkage_weight_at_pad == pytest.approx(static, rel=1e-12)


@pytest.mark.parametrize("name", AXLES)
def test_linkage_weight_at_the_pad(installed, name):
    """The corner's own weight at the tyre (Corner.pad_load, an equilibrium of constraint
    forces) against (a) the rig with gravity on and no spring, less its pad and carrier, and
    (b) virtual work: dU/ds of the bodies' potential energy U = sum m_i g z_i by central
    differences (step 1e-4 m, O(h^2) ~ 1e-9 relative). Tolerances 1e-9 and 1e-7 relative
    (measured 2e-15 and 4e-11). About 298 N: arms, upright and wheel of a 45 kg corner,
    the wheel's 19 kg carried whole."""
    p, t, axle, s, _ = installed[name]
    rig = KCRig(s.hp, p, t, SpringSetup())
    rig.m.opt.gravity[2] = -GRAVITY
    rig.reset()
    on_rig = rig.loads()["wheel_load"][0] - (PAD_MASS + CARRIER_MASS) * GRAVITY
    assert s.linkage_weight_at_pad == pytest.approx(on_rig, rel=1e-9)
    c = Corner(s.hp, 1, s.wheel)
    h = 1e-4
    energy = []
    for travel in (h, -h):
        c.set(travel)
        energy.append(GRAVITY * float(c.m.body_mass @ c.d.xipos[:, 2]))
    assert s.linkage_weight_at_pad == pytest.approx((energy[0] - energy[1]) / (2 * h), rel=1e-7)
    assert s.wheel.mass * GRAVITY < s.linkage_weight_at_pad < \
        p.axles[axle].unsprung_mass * GRAVITY


@pytest.mark.parametrize("name", ["sedan_dw_front", "sedan_mcpherson_front"])
def test_steering_map_against_the_rigs_closures(installed, name):
    """The quintic dl(delta) of each side against the rig's own closures at tie-rod changes
    of -20..+15 mm (road-wheel angles to ~8.9 deg): the map's angle error (the length error
    over the local slope d(dl)/d(delta)) stays under the fit residual ``steer_map_error``
    the set-up reports (< 1e-4 rad, the car module's bound); the two sides are mirror
    images (1e-9 rad)."""
    p, t, axle, s, _ = installed[name]
    assert s.steer_map_error < 1e-4
    rig = KCRig(s.hp, p, t, s.spring)
    for dl in (-0.02, -0.01, 0.005, 0.015):
        rig.reset()
        for k in range(1, 11):                        # walk out in small steps
            rig.set_travel(0.0, 0.0, tie_rod=dl * k / 10)
        meas = rig.measure()
        assert meas[0]["steer"] == pytest.approx(-meas[1]["steer"], abs=1e-9)
        for side in range(2):
            delta = meas[side]["steer"]
            coef = s.steer_map[side]
            dl_map = sum(c * delta ** (j + 1) for j, c in enumerate(coef))
            slope = sum((j + 1) * c * delta ** j for j, c in enumerate(coef))
            assert abs((dl_map - dl) / slope) < s.steer_map_error


def test_building_a_linkage_car_builds_no_rig():
    """A linkage car on both axles, built and stepped in a fresh interpreter, never imports
    the K&C rig or its tests (the rig depends on the car, not the reverse)."""
    code = (
        "import json, sys\n"
        "from vehicle.simulate import Simulation, make_car\n"
        "from vehicle.drivers import Driver\n"
        "car = make_car('sedan', overrides={'suspension.front.type': 'double_wishbone',"
        " 'suspension.rear.type': 'double_wishbone'})\n"
        "r = Simulation(car).run(0.05, Driver())\n"
        "print(json.dumps([m for m in ('vehicle.linkage.rig', 'vehicle.linkage.kc',"
        " 'vehicle.studies.kc_report') if m in sys.modules]))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=300, check=True)
    assert json.loads(out.stdout.strip().splitlines()[-1]) == []

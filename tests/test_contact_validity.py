"""Where each contact model stops being valid, and the enveloping model's force at a step
edge (vehicle.enveloping, vehicle.contact.enveloping_contact).

References: the geometry of a circle of radius R against a step of height h (its edge meets
the circle at acos(1 - h / R) from the downward radius; a ring rides it with the envelope
error h; a circle of radius Rc > R on a round hump is enveloped exactly), and the line
from the edge to the wheel centre, along which a radial (frictionless) contact force acts.
"""
from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from vehicle import callbacks, contact
from vehicle.drivers import cruise
from vehicle.enveloping import SINGLE_POINT_ERROR, _ring_envelope, contact_validity
from vehicle.params import load_preset
from vehicle.road import Feature, Road
from vehicle.simulate import Simulation, make_car
from vehicle.tyres import make_tyre

R = 0.344


def _step(h, x=8.0):
    return Road(features=(Feature("step", x, 1.0, h, ramp_length=0.002),))


def test_ring_envelope_closed_forms():
    ds = 1e-3
    u = np.arange(-1.0, 1.0, ds)
    # a step of h: the ring meets the edge at acos(1 - h / R) and departs by h at the edge
    h = 0.08
    env, off = _ring_envelope(np.where(u >= 0, h, 0.0), ds, R)
    assert np.max(env - np.where(u >= 0, h, 0.0)) == pytest.approx(h, abs=ds)
    assert np.max(np.arcsin(np.abs(off) / R)) == pytest.approx(math.acos(1 - h / R), abs=0.01)
    # a circular hump of radius 2 m: the ring's centre rides the concentric circle of
    # radius 2 + R, so its lowest point is sqrt((2 + R)^2 - u^2) - R above the hump's centre
    z = np.sqrt(4.0 - u ** 2) - 1.9
    env, _ = _ring_envelope(z, ds, R)
    top = np.abs(u) < 0.5
    assert np.max(np.abs(env - (np.sqrt((2.0 + R) ** 2 - u ** 2) - R - 1.9))[top]) < 1e-6


def test_validity_of_each_model():
    p1, t = load_preset("sedan"), make_tyre(load_preset("sedan"))
    p21 = load_preset("sedan", {"tyre.contact_points": 21})
    wide = load_preset("sedan", {"tyre.contact_points": 41, "tyre.contact_half_angle": 1.2})
    # the 0.3 m step: beyond both models (higher than the section height; its edge at
    # acos(1 - 0.3 / R) = 1.44 rad, outside the springs' +-0.6 rad)
    for p in (p1, p21):
        v = contact_validity(_step(0.3), p, t)
        assert not v["valid"] and "section height" in v["message"]
    assert "1.44 rad" in contact_validity(_step(0.3), p21, t)["message"]
    # a 50 mm step: beyond the single point (error 50 mm > 0.1 d0), within 21 springs
    # (its edge at 0.55 rad)
    assert not contact_validity(_step(0.05), p1, t)["valid"]
    assert contact_validity(_step(0.05), p21, t)["valid"]
    # a 0.1 m step: its edge at 0.79 rad: beyond +-0.6, within +-1.2
    assert not contact_validity(_step(0.1), p21, t)["valid"]
    assert contact_validity(_step(0.1), wide, t)["valid"]
    # a step below the single point's allowance is fine for it
    d0 = 3000.0 / t.vertical_stiffness
    assert contact_validity(_step(0.2 * SINGLE_POINT_ERROR * d0), p1, t)["valid"]


def test_shipped_hump_scenarios_are_valid():
    from vehicle.scenario import list_scenarios, load_scenario

    n = 0
    for name, _d, path in list_scenarios():
        sc = load_scenario(path)
        if sc.road.features:
            p = sc.vehicle()
            assert contact_validity(sc.road, p, make_tyre(p))["valid"], name
            n += 1
    assert n >= 5


def test_step_at_30kmh_warns_console_and_metadata(capsys):
    sim = Simulation(make_car("sedan"), _step(0.3))
    sim.reset(speeds=30 / 3.6)
    r = sim.run(1.5, cruise(30 / 3.6))
    err = capsys.readouterr().err
    assert "warning" in err and "not valid" in err and "step" in err
    v = r.meta["contact_validity"]
    assert v["model"] == "single point" and not v["valid"] and v["findings"]


def _edge_force(pipe, cx, cz, h, x_edge, npts, thmax):
    wp = pipe.iw[contact.H_WP]
    return contact.enveloping_contact(pipe.fw, pipe.iw[contact.H_ROAD], cx, 0.0, cz, 0.0, 1.0,
                                      0.0, R, npts, thmax, pipe.fw[wp + contact.WP_KR],
                                      pipe.fw[wp + contact.WP_KZ])


def test_enveloping_force_on_a_step_edge_points_from_the_edge_to_the_centre():
    """A wheel clear of the lower road (centre R + 2 mm above it) pressed onto a 0.1 m
    step's edge: the force points backwards and up along the edge-to-centre line (2 deg: the
    springs are 3 deg apart) while the tread touches the edge alone (up to ~1 cm)."""
    h, x_e = 0.1, 8.0
    sim = Simulation(make_car("sedan", {"tyre.contact_points": 41,
                                        "tyre.contact_half_angle": 1.2}), _step(h, x_e))
    cz = R + 0.002
    touched = 0
    for dx in np.linspace(-0.23, -0.19, 9):
        defl, nx, _ny, nz, px, _py, pz = _edge_force(sim.pipeline, x_e + dx, cz, h, x_e, 41, 1.2)
        if defl <= 0.0 or defl > 0.01:
            continue
        touched += 1
        edge_to_centre = math.atan2(cz - h, -dx)          # from the +x axis, up
        assert nx < 0.0 and nz > 0.0                       # backwards and up
        assert math.atan2(nz, -nx) == pytest.approx(edge_to_centre, abs=math.radians(2.0))
        # the contact point at the edge, within the springs' footprint on the face and the
        # top (the chord sqrt(2 R deflection): 26 mm at 1 cm)
        assert math.hypot(px - x_e, pz - h) < 0.02
    assert touched >= 3


def _corner_resultant(dx, dz, thmax):
    """The continuous radial-spring tyre on a step's corner, the edge ``dx`` ahead of and
    ``dz`` below the wheel centre: each ray at angle th from the downward radius is shortened
    to the face (distance dx / sin th) or the top (dz / cos th), whichever it meets first;
    returns the resultant's angle above the backward horizontal."""
    th = np.linspace(1e-6, thmax, 20001)
    s = np.minimum(np.where(th > 0, dx / np.sin(th), np.inf), dz / np.cos(th))
    face_first = np.arctan2(dx, dz) > th       # below the edge: the face
    s = np.where(face_first, dx / np.sin(th), dz / np.cos(th))
    c = np.maximum(R - s, 0.0)
    return math.atan2(np.sum(c * np.cos(th)), np.sum(c * np.sin(th)))


def test_enveloping_car_meets_the_step_edge_backwards_and_up():
    """The car at 10 km/h onto a 0.1 m step with springs over +-1.2 rad. Once the front
    wheel has left the lower road (its centre more than R above it) it bears on the step's
    corner alone: its normal force points backwards and up, along the edge-to-centre line
    at first contact; as the tread wraps the corner (the edge 7 cm inside the free radius)
    the springs bearing on the step's top, which push along their own rays, tilt it up to
    10 deg nearer the horizontal -- the continuous radial-spring tyre's own resultant
    (_corner_resultant), which the 41 springs on the heightfield match within 1.5 deg (their
    spacing is 3 deg)."""
    h, x_e, v = 0.1, 8.0, 10 / 3.6
    sim = Simulation(make_car("sedan", {"tyre.contact_points": 41,
                                        "tyre.contact_half_angle": 1.2}), _step(h, x_e))
    sim.reset(speeds=v)
    m, d, pipe = sim.model, sim.data, sim.pipeline
    sim.run(0.01, cruise(v))
    col = {n: i for i, n in enumerate(contact.OUT_COLUMNS)}
    up = sim.wheels[0].upright
    rows = []
    with callbacks.installed(d, pipe):
        for _ in range(4000):
            mujoco.mj_step(m, d)
            c = d.xpos[up]
            nx, nz, fz = pipe.out[0, col["nx"]], pipe.out[0, col["nz"]], pipe.out[0, col["fz"]]
            if c[0] < x_e - 0.02 and c[2] > R + 0.001 and fz > 100.0:
                rows.append((math.atan2(nz, -nx), math.atan2(c[2] - h, x_e - c[0]),
                             _corner_resultant(x_e - c[0], c[2] - h, 1.2)))
            if c[0] > x_e:
                break
    assert len(rows) >= 10
    for force, edge_line, model in rows:
        assert 0.0 < force < math.pi / 2                     # backwards and up
        assert force == pytest.approx(model, abs=math.radians(1.5))
        assert force <= edge_line + math.radians(1)          # tilted only to the horizontal

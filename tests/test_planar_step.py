"""The planar model's fixed RK4 step: 5 ms is converged for handling manoeuvres.

The model has no stiff dynamics (steady-state tyres, prescribed speed), so RK4 at 5 ms
matches 1 ms to 1e-6 of the peak yaw rate in the seed lane change (measured 1e-8). Speed:
bench/bench_planar.py.
"""
from __future__ import annotations

import numpy as np

from vehicle.analytic.planar import PlanarModel, simulate_cases
from vehicle.simulate import make_car


def _steer(t):
    t = np.asarray(t)
    return 0.025 * np.sin(2 * np.pi * 0.5 * np.maximum(t - 0.5, 0)) * ((t > 0.5) & (t < 2.5))


def test_rk4_at_5ms_matches_1ms():
    car = make_car("sedan")
    model = PlanarModel(car.params, car.tyre)
    out = {}
    for dt in (0.001, 0.005):
        out[dt] = simulate_cases(model, 10.0, dt, steer=_steer, speed=22.2,
                                 output_every=int(round(0.01 / dt)))
    a, b = out[0.001], out[0.005]
    for ch in ("yaw_rate", "ay", "side_slip"):
        ref = a[ch][0]
        assert np.max(np.abs(b[ch][0] - ref)) <= 1e-6 * np.max(np.abs(ref)), ch


def test_roll_centre_heights_in_the_roll_stiffness_law():
    """Milliken with roll centres (docs/closed_forms.md): per axle
    dFz = ay/t (m_s h' K_i/sum K + m_s,i z_RC,i + m_u,i z_W,i), h' = h_s - roll-axis height
    at the sprung CG. The total transfer moment is m_s h_s + sum m_u z_W whatever the roll
    centres; a higher front roll centre moves transfer to the front."""
    from vehicle.derived import derive

    car = make_car("sedan")
    p, d = car.params, derive(car.params, car.tyre)
    zf, zr = 0.085, 0.02
    ground = PlanarModel(p, car.tyre)._lateral_coefficients()
    rc = PlanarModel(p, car.tyre, roll_centres=(zf, zr))._lateral_coefficients()
    L, ms, hs = p.wheelbase, p.sprung_mass, p.cg_height
    kf, kr = d.front.roll_stiffness, d.rear.roll_stiffness
    h_arm = hs - (zf * p.b / L + zr * p.a / L)
    expect_f = (ms * h_arm * kf / (kf + kr) + ms * p.b / L * zf
                + 2 * p.front.unsprung_mass * d.front.wheel_centre_height) / p.front.track
    assert rc[0] == np.float64(rc[0]) and abs(rc[0] - expect_f) < 1e-9 * expect_f
    total = lambda c: c[0] * p.front.track + c[1] * p.rear.track  # noqa: E731
    assert abs(total(rc) - total(ground)) < 1e-9 * total(ground)
    assert rc[0] > ground[0]

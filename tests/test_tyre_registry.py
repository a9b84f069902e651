"""A user's own tyre through the registry, end to end (README: "Your own tyre"): a plain-Python
tyre registered with vehicle.tyres.register is a valid ``tyre.model`` in a vehicle file, the
file loads, the car builds and runs, and the run is the same as the shipped compiled linear
tyre's with the same constants.

Reference: the compiled linear kernel (vehicle.tyres.fiala.linear_forces) against a NumPy
linear tyre written here, Fx = C_kappa kappa, Fy = -C_alpha alpha, Mz = -trail Fy,
My = -C_r Fz R0 sgn(vx) (smoothed as the kernel's); both go through the same contact
pipeline, so the channels agree to round-off (tolerance 1e-6 relative to each channel's
peak; measured 0: the same operations in the same order).
"""
from __future__ import annotations

import numpy as np
import pytest

from vehicle import paths, tyres
from vehicle.drivers import Constant, Driver, SpeedPI, Step, Steering
from vehicle.params import ParameterError, load_vehicle
from vehicle.simulate import Simulation, make_car
from vehicle.tyres.base import Tyre, smooth_sign
from vehicle.tyres.fiala import V_SIGN_EPS, LinearTyre

NAME = "user_numpy_linear"


class NumpyLinearTyre(Tyre):
    """A linear tyre in plain NumPy (no compiled kernel: the pipeline's Python path)."""

    name = NAME

    def __init__(self, *, unloaded_radius, width, vertical_stiffness, vertical_damping,
                 cslip, calpha, rolling_resistance, relaxation_length_kappa,
                 relaxation_length_alpha, trail, **_unused):
        self.unloaded_radius, self.width = unloaded_radius, width
        self.vertical_stiffness, self.vertical_damping = vertical_stiffness, vertical_damping
        self.cslip, self.calpha, self.cr, self.trail = cslip, calpha, rolling_resistance, trail
        self.sigma = (relaxation_length_kappa, relaxation_length_alpha)
        self.calls = 0

    def forces(self, fz, kappa, alpha, gamma, vx, mu=1.0, side=1):
        self.calls += 1
        fz, kappa, alpha, vx = np.broadcast_arrays(*(np.asarray(v, float)
                                                     for v in (fz, kappa, alpha, vx)))
        loaded = fz > 0.0
        fy = np.where(loaded, -self.calpha * alpha, 0.0)
        sgn = np.array([smooth_sign(float(v), V_SIGN_EPS) for v in vx.reshape(-1)]
                       ).reshape(vx.shape)
        return np.stack([np.where(loaded, self.cslip * kappa, 0.0), fy, -self.trail * fy,
                         np.where(loaded, -self.cr * fz * self.unloaded_radius * sgn, 0.0)],
                        axis=-1)

    def relaxation_lengths(self, fz, side=1):
        fz = np.atleast_1d(np.asarray(fz, float))
        return np.column_stack([np.full(fz.shape, self.sigma[0]),
                                np.full(fz.shape, self.sigma[1])])


def _constants(params) -> dict:
    return {**params.raw["tyre"]["fiala"], "trail": 0.03}


@pytest.fixture
def registered():
    tyres.register(NAME, lambda params: NumpyLinearTyre(**_constants(params)))
    try:
        yield
    finally:
        tyres._REGISTRY.pop(NAME)


def _vehicle_file(tmp_path):
    text = (paths.presets_dir() / "sedan.toml").read_text()
    assert 'model = "fiala"' in text
    car = tmp_path / "my_car.toml"
    car.write_text(text.replace('model = "fiala"', f'model = "{NAME}"', 1)
                   .replace('file = "sedan.tir"', 'file = ""', 1))
    return car


def test_an_unregistered_model_is_refused_with_the_registered_names(tmp_path):
    with pytest.raises(ParameterError, match=f"'{NAME}' is not one of 'fiala', 'linear', "
                                             "'magic_formula'"):
        load_vehicle(_vehicle_file(tmp_path))


def test_a_registered_python_tyre_validates_builds_and_runs(tmp_path, registered):
    """The vehicle file names the registered model; make_car builds it through the registry
    and a 0.02 rad step steer at 20 m/s gives the same run as the compiled linear tyre with
    the same constants; the car turns left (ISO: positive yaw rate and lateral
    acceleration)."""
    p = load_vehicle(_vehicle_file(tmp_path))
    assert p.tyre_model == NAME
    car = make_car(p)
    assert isinstance(car.tyre, NumpyLinearTyre)
    compiled = make_car(p, tyre=LinearTyre(**{k: v for k, v in _constants(p).items()
                                              if k not in ("umin", "umax")}))

    def run(spec):
        sim = Simulation(spec)
        sim.reset(speeds=20.0)
        return sim.run(2.0, Driver(Steering(Step(0.02, t0=0.2)), SpeedPI(Constant(20.0))))

    a, b = run(car), run(compiled)
    assert car.tyre.calls >= 2000          # the pipeline asked the Python tyre every step
    for ch in ("yaw_rate", "ay", "roll", "fy_fl", "fz_rr", "speed"):
        scale = float(np.max(np.abs(b[ch])))
        assert np.max(np.abs(a[ch] - b[ch])) <= 1e-6 * scale, ch
    assert a["yaw_rate"][-1] > 0.05 and a["ay"][-1] > 1.0

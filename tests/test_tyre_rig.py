"""The tyre rig: forces measured through the real callback path equal the tyre's own curve.

The rig imposes speed, slip angle, camber and spin (vehicle/tyre_rig.py); the reference is
the tyre model evaluated directly at the *imposed* slips (and the measured load). Agreement
within 1 % of the peak force mu*Fz checks the contact geometry, contact-point velocity, slip
definitions, ISO-W axes and force application; the small remainder is the rig's own
compliance (the spin decays by < 1e-5 over the settling time, the load carries the tyre's
vertical damping).
"""
from __future__ import annotations

import json

import numpy as np
import pytest

from vehicle.cli import main
from vehicle.params import load_preset
from vehicle.tyre_rig import TyreRig
from vehicle.tyres import make_tyre
from vehicle.tyres.magic_formula import MagicFormulaTyre

from data_files import MF52, MF61, MFPY, readme_numbers

POINTS = [(0.0, 0.0, 0.05), (0.05, 0.0, 0.0), (0.05, 0.0, -0.1), (-0.1, 0.02, 0.05),
          (0.15, -0.03, 0.2)]


def _tyres():
    return {
        "fiala": make_tyre(load_preset("sedan")),
        "sedan_mf61": make_tyre(load_preset("sedan", {"tyre.model": "magic_formula"})),
        "mfeval_mf52": MagicFormulaTyre.from_file(MF52),
    }


@pytest.mark.slow
@pytest.mark.parametrize("name", ["fiala", "sedan_mf61", "mfeval_mf52"])
def test_rig_forces_equal_model_curve(name):
    tyre = _tyres()[name]
    fz = 3500.0
    mu_peak = max(tyre.peak_friction(fz))
    for alpha, gamma, kappa in POINTS:
        rig = TyreRig(tyre, fz, alpha=alpha, gamma=gamma)
        p = rig.measure(kappa, speed=15.0)
        assert p.alpha_measured == pytest.approx(alpha, abs=2e-4)
        assert p.gamma_measured == pytest.approx(gamma, abs=1e-6)
        assert p.kappa_measured == pytest.approx(kappa, abs=5e-4)
        ref = np.atleast_2d(tyre.forces(p.fz_measured, kappa, alpha, gamma, 15.0))[0]
        got = rig.applied_force_in_wheel_frame()
        scale = mu_peak * fz
        assert abs(got[0] - ref[0]) < 0.01 * scale, (alpha, gamma, kappa, got, ref)
        assert abs(got[1] - ref[1]) < 0.01 * scale, (alpha, gamma, kappa, got, ref)
        assert got[2] == pytest.approx(p.fz_measured, rel=1e-9)


def test_rig_signs_iso():
    """Positive slip angle -> negative Fy; driving slip -> positive Fx (vehicle.conventions)."""
    tyre = _tyres()["fiala"]
    rig = TyreRig(tyre, 3000.0, alpha=0.05)
    rig.measure(0.05)
    fx, fy, _ = rig.applied_force_in_wheel_frame()
    assert fy < -500.0 and fx > 500.0


def test_cli_tyre_json_closed_form(capsys):
    """`vehicle tyre --stiffness` on a public MF 6.1 file: Kya and Kxk at FNOMIN match the
    closed forms of tests/data/README.md (137436.3 N/rad, 222209.7 N) within 0.5 %
    (the numerical slope is taken at zero slip, the closed form at the curve's own origin,
    which the file's small shifts move)."""
    fz0, kxk, kya = readme_numbers()[MF61]
    assert main(["tyre", str(MF61), "--fz", str(fz0), "--stiffness", "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    # signed, as MFeval gives them (Kya < 0: Fy ~ -C alpha in ISO-W)
    assert res["Kya_N_per_rad"] == pytest.approx(kya, rel=5e-3)
    assert res["Kxk_N"] == pytest.approx(kxk, rel=5e-3)


def test_cli_tyre_curves_files(tmp_path):
    f = MFPY
    assert main(["tyre-curves", str(f), "--out", str(tmp_path), "--loads", "1500,3000"]) == 0
    for name in ("tyre_curves.csv", "fy.png", "fx.png", "mz.png", "friction_ellipse.png"):
        assert (tmp_path / name).stat().st_size > 1000
    data = np.loadtxt(tmp_path / "tyre_curves.csv", delimiter=",", skiprows=1)
    # columns: alpha, kappa, (fy, mz, fx) per load; at 3000 N (FNOMIN) the peak |Fy| is
    # D = PDY1 * Fz within the curve's resolution (the file's shifts are small)
    tir = MagicFormulaTyre.from_file(f).tir
    peak = np.max(np.abs(data[:, 5]))
    assert peak == pytest.approx(abs(tir.number("PDY1")) * 3000.0, rel=0.03)


def test_cli_bad_tir_is_clear(tmp_path, capsys):
    bad = tmp_path / "bad.tir"
    bad.write_text("[MODEL]\nFITTYP = 99\n")
    assert main(["tyre", str(bad), "--fz", "3000"]) == 2
    err = capsys.readouterr().err
    assert "bad.tir" in err

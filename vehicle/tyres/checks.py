"""Sanity checks of a Magic Formula tyre: coefficients that make the formula give NaN or
infinite forces, or a degenerate curve, are refused when the file is loaded, naming the key.

Two layers (both raise :class:`vehicle.tyres.tir.TirError` with the file and line):

1. Per key (:data:`KEY_RULES`): the shape factors ``PCX1``, ``PCY1``, ``QCZ1`` must lie in
   (0, 4] (C = 0 gives no force at any slip: sin(0) = 0; C > 4 folds the curve back on itself
   several times); the peak friction ``PDX1``, ``PDY1`` in 0.05..5 in magnitude (public
   files hold 0.8..1.2); the slip stiffness factors ``PKX1``, ``PKY1`` non-zero and at most
   500 in magnitude (public files: 10..33); the sizes and loads in physical ranges
   (``FNOMIN`` 100 N .. 1 MN, ``UNLOADED_RADIUS`` 0.05..3 m, ...). Every other coefficient
   (``P*``, ``Q*``, ``R*``, ``S*``, scaling ``L*``) must be finite and at most
   :data:`MAX_COEFFICIENT` in magnitude: the largest in the public files is RBY4 = 1747, while
   1e308 overflows the products of the formula into inf and NaN.
2. A numerical sweep (:func:`check_forces`): Fx, Fy, Mz, My at loads 0.25..2 FNOMIN (within
   the file's load range), slip ratios -1..1, slip angles -0.5..0.5 rad, inclinations 0 and
   +-0.1 rad must all be finite, and the peak |Fx| / Fz and |Fy| / Fz at FNOMIN on a dry road
   must lie in 0.05..5 (a tyre that gives no lateral force is degenerate, one that gives five
   times its load is not a tyre). Its message lists the coefficients that set the culprit.
"""
from __future__ import annotations

import math
import re

from vehicle.tyres.tir import TirError, TirFile

#: Upper bound on |value| of any Magic Formula coefficient (module docstring).
MAX_COEFFICIENT = 1e5
#: key -> (lo, hi, what) for |value| (``abs_value``) or value; hi inclusive, lo exclusive
#: when 0.
KEY_RULES: dict[str, tuple[float, float, bool, str]] = {
    "PCX1": (0.0, 4.0, False, "shape factor Cx"),
    "PCY1": (0.0, 4.0, False, "shape factor Cy"),
    "QCZ1": (0.0, 4.0, False, "shape factor of the pneumatic trail"),
    "PDX1": (0.05, 5.0, True, "peak longitudinal friction at FNOMIN"),
    "PDY1": (0.05, 5.0, True, "peak lateral friction at FNOMIN"),
    "PKX1": (0.0, 500.0, True, "longitudinal slip stiffness / Fz"),
    "PKY1": (0.0, 500.0, True, "cornering stiffness / FNOMIN"),
    "FNOMIN": (100.0, 1e6, False, "nominal load [N]"),
    "UNLOADED_RADIUS": (0.05, 3.0, False, "unloaded radius [m]"),
    "WIDTH": (0.02, 2.0, False, "width [m]"),
    "VERTICAL_STIFFNESS": (1e3, 1e9, False, "vertical stiffness [N/m]"),
    "LONGVL": (0.0, 200.0, False, "reference speed [m/s]"),
    "VXLOW": (0.0, 50.0, False, "low-speed threshold [m/s]"),
}
_COEFFICIENT = re.compile(r"[PQRS][A-Z]{1,4}\d+|L[A-Z]+")
#: the coefficients behind each output (named in the numerical check's message)
_CULPRITS = {
    "Fx": ("PCX1", "PDX1", "PKX1", "PEX1", "LMUX", "LKX", "LCX"),
    "Fy": ("PCY1", "PDY1", "PKY1", "PKY2", "PEY1", "LMUY", "LKY", "LCY"),
    "Mz": ("QBZ1", "QCZ1", "QDZ1", "QEZ1", "QDZ6", "LTR", "LRES"),
    "My": ("QSY1", "QSY2", "QSY3", "QSY4", "LMY"),
}
FRICTION_RANGE = (0.05, 5.0)


def check_coefficients(tir: TirFile) -> None:
    """Layer 1 of the module docstring."""
    for sec, values in tir.sections.items():
        if sec == "UNITS":
            continue
        for key, val in values.items():
            if isinstance(val, str):
                continue
            rule = KEY_RULES.get(key)
            if rule is not None:
                lo, hi, use_abs, what = rule
                v = abs(val) if use_abs else val
                ok = math.isfinite(v) and (v > lo if lo == 0.0 else v >= lo) and v <= hi
                if not ok:
                    rng = f"{'(' if lo == 0.0 else '['}{lo:g}, {hi:g}]"
                    raise TirError(f"{tir.where(key, sec)}: {key} = {val!r} ({what}) must "
                                   f"{'in magnitude ' if use_abs else ''}lie in {rng}")
            elif _COEFFICIENT.fullmatch(key) and not (math.isfinite(val)
                                                      and abs(val) <= MAX_COEFFICIENT):
                raise TirError(f"{tir.where(key, sec)}: {key} = {val!r} is not a plausible "
                               f"Magic Formula coefficient (finite, |value| <= "
                               f"{MAX_COEFFICIENT:g}); it would overflow the forces")


def check_forces(tyre, kernel) -> None:
    """Layer 2 of the module docstring; ``kernel`` is a plain-Python ``mf_forces``
    (vehicle.tyres.magic_formula.python_kernels), so that no compilation is needed."""
    tir = tyre.tir
    fz0 = tyre.fnomin
    lo, hi = tyre.limits["fz"]
    loads = sorted({min(max(f * fz0, lo if lo > 0 else 0.0), hi) for f in (0.25, 1.0, 2.0)})
    kappas = (-1.0, -0.3, -0.1, -0.02, 0.0, 0.02, 0.1, 0.3, 1.0)
    alphas = (-0.5, -0.15, -0.05, 0.0, 0.05, 0.15, 0.5)
    p = tyre.params_for(1)
    peak = {"Fx": 0.0, "Fy": 0.0}
    for fz in loads:
        for gamma in (0.0, 0.1, -0.1):
            for kappa in kappas:
                for alpha in alphas:
                    if kappa and alpha and abs(kappa) < 0.3:
                        continue  # combined slip at a few corners is enough
                    out = kernel(p, fz, kappa, alpha, gamma, tyre_speed(tyre), 1.0)
                    for name, v in zip(("Fx", "Fy", "Mz", "My"), out):
                        if not math.isfinite(v):
                            raise TirError(
                                f"{tir.source}: {name} = {v} at Fz = {fz:g} N, kappa = "
                                f"{kappa:g}, alpha = {alpha:g} rad, gamma = {gamma:g} rad: "
                                f"check {_coefficients_text(tir, name)}")
                    if fz == fz0 and gamma == 0.0:
                        peak["Fx"] = max(peak["Fx"], abs(out[0]) / fz)
                        peak["Fy"] = max(peak["Fy"], abs(out[1]) / fz)
    if fz0 not in loads:
        return
    for name, mu in peak.items():
        if not FRICTION_RANGE[0] <= mu <= FRICTION_RANGE[1]:
            raise TirError(f"{tir.source}: the peak |{name}| / Fz at FNOMIN is {mu:.3g}, "
                           f"outside {FRICTION_RANGE[0]:g}..{FRICTION_RANGE[1]:g} (a "
                           f"degenerate curve): check {_coefficients_text(tir, name)}")


def tyre_speed(tyre) -> float:
    """A rolling speed for the checks: the file's reference speed LONGVL [m/s]."""
    return float(tyre.tir.number("LONGVL", default=20.0))


def _coefficients_text(tir: TirFile, output: str) -> str:
    given = [f"{k} = {tir.get(k)!r}" for k in _CULPRITS[output] if k in tir]
    return ", ".join(given) or "its coefficients"


def check_tyre(tyre, kernel) -> None:
    """Both layers on a built MagicFormulaTyre."""
    check_coefficients(tyre.tir)
    check_forces(tyre, kernel)


__all__ = ["check_coefficients", "check_forces", "check_tyre", "KEY_RULES", "MAX_COEFFICIENT"]

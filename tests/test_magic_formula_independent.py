"""The Magic Formula kernel against a second implementation written here.

``Reference`` below evaluates the published MF 5.2 / 6.1 equations (Pacejka 2012, sec. 4.3.2,
eqs. 4.E1-4.E78; Besselink et al. 2010, appendix) in vectorised NumPy, in the form
docs/magic_formula.md states for this project (no sgn(Vcx) factors, road friction in every
LMUX/LMUY, the VXLOW fade, input limits, load fade below FZMIN, TYRESIDE mirroring). It reads
the coefficients with its own few lines of parsing (``read_coefficients``), so neither
vehicle/tyres/magic_formula.py nor vehicle/tyres/tir.py is on its path.

The kernel and the reference are compared on hundreds of random points per file (load,
slips, camber, speed down to rest and in reverse, road friction, both wheel sides, limits
on and off) for the three public files of tests/data and the project's sedan.tir, and once
more with every optional coefficient of the file set to a nonzero value and every scaling
factor away from 1 (``populated``), so that no term hides behind a zero in the data.
Tolerance: 1e-9 of FNOMIN (of FNOMIN R0 for moments): the same formulas in another order,
so only rounding separates them.
"""
from __future__ import annotations

import math
import re
import warnings

import numpy as np
import pytest

from vehicle.tyres.magic_formula import (DEFAULT_VERTICAL_DAMPING, MagicFormulaTyre,
                                         benchmark_kernel, mf_coefficients, mf_forces,
                                         mf_relaxation)
from vehicle.tyres.tir import TirError, read_tir

from data_files import MF52, MF61, MFPY, SEDAN_TIR

FILES = {"mfeval52": MF52, "mfeval61": MF61, "mfpy52": MFPY, "sedan61": SEDAN_TIR}
EPS = 1e-6          # docs/magic_formula.md: the B-factor denominators move away from 0 by this


# ------------------------------------------------------------------- the coefficients --
_LINE = re.compile(r"^\s*([A-Za-z_][A-Za-z0-9_]*)\s*=\s*('[^']*'|[^$!]*)")


def read_coefficients(path) -> dict:
    """KEY = value lines of an SI .tir file (its [UNITS] section skipped): numbers as
    float, quoted words as str."""
    out = {}
    section = ""
    for line in path.read_text(encoding="latin-1").splitlines():
        if line.strip().startswith("["):
            section = line.strip().strip("[]").strip().upper()
        m = _LINE.match(line)
        if not m or section == "UNITS":
            continue
        key, val = m.group(1).upper(), m.group(2).strip()
        value = val.strip("'") if val.startswith("'") else float(val.replace("D", "e"))
        if key in out and out[key] != value:
            raise AssertionError(f"{path}: {key} given twice with different values")
        out[key] = value
    return out


def version_of(c: dict) -> str:
    fit = int(c.get("FITTYP", 0))
    return {6: "5.2", 21: "5.2", 61: "6.1", 62: "6.2"}[fit]


class Reference:
    """The equations of docs/magic_formula.md for arrays of inputs (see the module docstring).

    ``c``: coefficient dict; ``use_limits`` and ``pressure`` as MagicFormulaTyre's."""

    SCALINGS = ("LFZO", "LCX", "LMUX", "LEX", "LKX", "LHX", "LVX", "LGAX", "LCY", "LMUY", "LEY",
                "LKY", "LHY", "LVY", "LGAY", "LTR", "LRES", "LGAZ", "LXAL", "LYKA", "LVYKA",
                "LS", "LKYC", "LKZC", "LMY", "LSGKP", "LSGAL")

    def __init__(self, c: dict, use_limits=True, pressure=None):
        self.c = c
        self.v6 = version_of(c) != "5.2"
        self.use_limits = use_limits
        if self.v6:
            p0 = c["NOMPRES"]
            p = c.get("INFLPRES", p0) if pressure is None else pressure
            if use_limits:
                p = min(max(p, c.get("PRESMIN", -math.inf)), c.get("PRESMAX", math.inf))
            self.pressure = p
            self.dpi = (p - p0) / p0
        else:
            self.dpi = 0.0

    def k(self, name):
        """A coefficient: scalings default to 1 (LMUV to 0), everything else to 0; the
        coefficients that exist only in the other version are 0."""
        only_6x = {"PEY5", "PKY5", "PKY6", "PKY7", "RBX3", "RBY4", "QDZ10", "QDZ11", "QSY5",
                   "QSY6", "QSY7", "QSY8", "PPX1", "PPX2", "PPX3", "PPX4", "PPY1", "PPY2",
                   "PPY3", "PPY4", "PPY5", "PPZ1", "PPZ2"}
        if (name in only_6x and not self.v6) or (name == "PHY3" and self.v6):
            return 0.0
        return float(self.c.get(name, 1.0 if name in self.SCALINGS else 0.0))

    def mirror(self, side):
        own = str(self.c.get("TYRESIDE", "LEFT")).strip().upper() == "LEFT"
        return np.where((np.asarray(side) == 1) == own, 1.0, -1.0)

    def limits(self, name_lo, name_hi):
        if not self.use_limits:
            return -math.inf, math.inf
        return self.c.get(name_lo, -math.inf), self.c.get(name_hi, math.inf)

    def evaluate(self, fz, kappa, alpha, gamma, vx, mu=1.0, side=1):
        k = self.k
        fz, kappa, alpha, gamma, vx, mu, side = (np.asarray(a, dtype=float) for a in
                                                 np.broadcast_arrays(fz, kappa, alpha, gamma,
                                                                     vx, mu, side))
        mirror = self.mirror(side)
        alpha, gamma = alpha * mirror, gamma * mirror
        fade = np.ones_like(fz)
        lifted = ~(fz > 0.0)
        if self.use_limits:
            fzmin = max(self.c.get("FZMIN", 0.0), 0.0)
            fzmax = self.c.get("FZMAX", math.inf)
            fade = np.where(fz < fzmin, fz / fzmin if fzmin > 0 else 1.0, 1.0)
            fz = np.clip(fz, fzmin, fzmax)
            kappa = np.clip(kappa, *self.limits("KPUMIN", "KPUMAX"))
            alpha = np.clip(alpha, *self.limits("ALPMIN", "ALPMAX"))
            gamma = np.clip(gamma, *self.limits("CAMMIN", "CAMMAX"))
        fz = np.where(lifted, 1.0, fz)            # any load; the lifted rows are zeroed below
        fnomin, r0 = k("FNOMIN"), k("UNLOADED_RADIUS")
        fz0 = fnomin * k("LFZO")
        dfz = (fz - fz0) / fz0
        dpi = self.dpi
        speed = np.abs(vx)
        w = np.where(speed < k("VXLOW"), 0.5 - 0.5 * np.cos(np.pi * speed / k("VXLOW")), 1.0)
        if self.v6:
            a_s, g_s = np.tan(alpha), np.sin(gamma)
            gx, gy, gz = gamma, g_s, g_s
        else:
            a_s, g_s = alpha, gamma
            gx, gy, gz = gamma * k("LGAX"), gamma * k("LGAY"), gamma * k("LGAZ")
        vs = speed * np.sqrt(kappa ** 2 + np.tan(alpha) ** 2)
        decay = 1.0 + k("LMUV") * vs / k("LONGVL")
        lmx, lmy = mu * k("LMUX") / decay, mu * k("LMUY") / decay

        def magic(b, cc, d, e, x):
            return d * np.sin(cc * np.arctan(b * x - e * (b * x - np.arctan(b * x))))

        def bfac(kk, cc, d):
            cd = cc * d
            return kk / np.where(cd >= 0, cd + EPS, cd - EPS)

        def sgn(x):
            return np.where(x >= 0, 1.0, -1.0)

        def quad(p1, p2):
            return 1.0 + k(p1) * dpi + k(p2) * dpi ** 2

        # pure longitudinal slip
        cx = k("PCX1") * k("LCX")
        dx = (k("PDX1") + k("PDX2") * dfz) * quad("PPX3", "PPX4") * (1 - k("PDX3") * gx ** 2) \
            * lmx * fz
        kxk = fz * (k("PKX1") + k("PKX2") * dfz) * np.exp(k("PKX3") * dfz) * quad("PPX1", "PPX2") \
            * k("LKX")
        bx = bfac(kxk, cx, dx)
        shx = (k("PHX1") + k("PHX2") * dfz) * k("LHX") * w
        svx = fz * (k("PVX1") + k("PVX2") * dfz) * k("LVX") * lmx * w
        kx = kappa + shx
        ex = np.minimum((k("PEX1") + k("PEX2") * dfz + k("PEX3") * dfz ** 2)
                        * (1 - k("PEX4") * sgn(kx)) * k("LEX"), 1.0)
        fx0 = magic(bx, cx, dx, ex, kx) + svx

        # pure lateral slip
        def kya_at(g):
            if self.v6:
                return (k("PKY1") * fz0 * (1 + k("PPY1") * dpi) * (1 - k("PKY3") * np.abs(g))
                        * np.sin(k("PKY4") * np.arctan(fz / fz0 / ((k("PKY2") + k("PKY5") * g ** 2)
                                                              * (1 + k("PPY2") * dpi))))
                        * k("LKY"))
            return (k("PKY1") * fz0 * np.sin(2 * np.arctan(fz / (k("PKY2") * fz0)))
                    * (1 - k("PKY3") * np.abs(g)) * k("LKY"))

        kya = kya_at(gy)
        cy = k("PCY1") * k("LCY")
        muy0 = (k("PDY1") + k("PDY2") * dfz) * quad("PPY3", "PPY4")     # muy without camber
        if self.v6:
            svyg = fz * (k("PVY3") + k("PVY4") * dfz) * g_s * k("LKYC") * lmy
            kyg0 = fz * (k("PKY6") + k("PKY7") * dfz) * (1 + k("PPY5") * dpi) * k("LKYC")
            shy = ((k("PHY1") + k("PHY2") * dfz) * k("LHY") + (kyg0 * g_s - svyg) / kya) * w
            svy = (fz * (k("PVY1") + k("PVY2") * dfz) * k("LVY") * lmy + svyg) * w
            muy = muy0 * (1 - k("PDY3") * g_s ** 2) * lmy
            ay = a_s + shy
            ey = (k("PEY1") + k("PEY2") * dfz) * (1 + k("PEY5") * g_s ** 2
                                                - (k("PEY3") + k("PEY4") * g_s) * sgn(ay)) * k("LEY")
        else:
            shy = ((k("PHY1") + k("PHY2") * dfz) * k("LHY") + k("PHY3") * gy) * w
            svy = fz * ((k("PVY1") + k("PVY2") * dfz) * k("LVY")
                        + (k("PVY3") + k("PVY4") * dfz) * gy) * lmy * w
            muy = muy0 * (1 - k("PDY3") * gy ** 2) * lmy
            ay = a_s + shy
            ey = (k("PEY1") + k("PEY2") * dfz) * (1 - (k("PEY3") + k("PEY4") * gy) * sgn(ay)) \
                * k("LEY")
        ey = np.minimum(ey, 1.0)
        dy = muy * fz
        by = bfac(kya, cy, dy)
        fy0 = magic(by, cy, dy, ey, ay) + svy

        # combined slip
        def weighting(b, cc, e, x, sh):
            def g(v):
                return np.cos(cc * np.arctan(b * v - e * (b * v - np.arctan(b * v))))
            return g(x) / g(sh)

        bxa = (k("RBX1") + k("RBX3") * g_s ** 2) / np.sqrt(1 + (k("RBX2") * kappa) ** 2) * k("LXAL")
        exa = min(k("REX1"), 1.0) if False else np.minimum(k("REX1") + k("REX2") * dfz, 1.0)
        gxa = weighting(bxa, k("RCX1"), exa, a_s + k("RHX1"), k("RHX1"))
        fx = gxa * fx0
        shyk = k("RHY1") + k("RHY2") * dfz
        eyk = np.minimum(k("REY1") + k("REY2") * dfz, 1.0)
        byk = (k("RBY1") + k("RBY4") * g_s ** 2) / np.sqrt(1 + (k("RBY2") * (a_s - k("RBY3"))) ** 2) \
            * k("LYKA")
        gyk = weighting(byk, k("RCY1"), eyk, kappa + shyk, shyk)
        dvyk = muy * fz * (k("RVY1") + k("RVY2") * dfz + k("RVY3") * gy) / np.sqrt(
            1 + (k("RVY4") * a_s) ** 2)
        svyk = dvyk * np.sin(k("RVY5") * np.arctan(k("RVY6") * kappa)) * k("LVYKA") * w
        fy = gyk * fy0 + svyk

        # aligning moment
        lmy_b = np.maximum(lmy, EPS)
        sht = k("QHZ1") + k("QHZ2") * dfz + (k("QHZ3") + k("QHZ4") * dfz) * gz
        at = a_s + sht
        ar = a_s + shy + svy / kya
        bt = ((k("QBZ1") + k("QBZ2") * dfz + k("QBZ3") * dfz ** 2)
              * (1 + k("QBZ4") * gz + k("QBZ5") * np.abs(gz)) * k("LKY") / lmy_b)
        ct = k("QCZ1")
        dt = (fz * (r0 / fz0) * (k("QDZ1") + k("QDZ2") * dfz) * (1 - k("PPZ1") * dpi)
              * (1 + k("QDZ3") * gz + k("QDZ4") * gz ** 2) * k("LTR"))
        et = np.minimum((k("QEZ1") + k("QEZ2") * dfz + k("QEZ3") * dfz ** 2)
                        * (1 + (k("QEZ4") + k("QEZ5") * gz) * 2 / np.pi * np.arctan(bt * ct * at)),
                        1.0)
        br = k("QBZ9") * k("LKY") / lmy_b + k("QBZ10") * by * cy
        if self.v6:
            dr = fz * r0 * ((k("QDZ6") + k("QDZ7") * dfz) * k("LRES")
                            + ((k("QDZ8") + k("QDZ9") * dfz) * (1 + k("PPZ2") * dpi)
                               + (k("QDZ10") + k("QDZ11") * dfz) * np.abs(g_s)) * g_s * k("LKZC")) \
                * lmy
        else:
            dr = fz * r0 * ((k("QDZ6") + k("QDZ7") * dfz) * k("LRES")
                            + (k("QDZ8") + k("QDZ9") * dfz) * gz) * lmy
        ratio = kxk / kya * kappa
        if self.v6:
            at_eq = np.hypot(at, ratio) * sgn(at)
            ar_eq = np.hypot(ar, ratio) * sgn(ar)
        else:
            at_eq = np.arctan(np.hypot(np.tan(at), ratio)) * sgn(at)
            ar_eq = np.arctan(np.hypot(np.tan(ar), ratio)) * sgn(ar)
        cos_a = np.cos(alpha)
        t = dt * np.cos(ct * np.arctan(bt * at_eq - et * (bt * at_eq - np.arctan(bt * at_eq)))) \
            * cos_a * w
        mzr = dr / np.sqrt(1 + (br * ar_eq) ** 2) * cos_a * w
        s = r0 * (k("SSZ1") + k("SSZ2") * fy / fz0 + (k("SSZ3") + k("SSZ4") * dfz) * gz) * k("LS")
        if self.v6:
            # Fy' = Gyk Fy0(gamma = 0): Kya, SHy, SVy, muy, Ey at zero camber (4.E74)
            kya_n = kya_at(0.0)
            shy_n = (k("PHY1") + k("PHY2") * dfz) * k("LHY") * w
            svy_n = fz * (k("PVY1") + k("PVY2") * dfz) * k("LVY") * lmy * w
            ay_n = a_s + shy_n
            ey_n = np.minimum((k("PEY1") + k("PEY2") * dfz) * (1 - k("PEY3") * sgn(ay_n))
                              * k("LEY"), 1.0)
            dy_n = muy0 * lmy * fz
            fy_p = gyk * (magic(bfac(kya_n, cy, dy_n), cy, dy_n, ey_n, ay_n) + svy_n)
        else:
            fy_p = fy - svyk
        mz = -t * fy_p + mzr + s * fx

        # rolling resistance
        vr = vx / k("LONGVL")
        base = k("QSY1") + k("QSY2") * fx / fnomin + k("QSY3") * np.abs(vr) + k("QSY4") * vr ** 4
        if self.v6:
            p_ratio = (self.pressure / k("NOMPRES")) ** k("QSY8")
            my = (-r0 * fnomin * k("LMY") * (base + (k("QSY5") + k("QSY6") * fz / fnomin)
                                            * gamma ** 2)
                  * (fz / fnomin) ** k("QSY7") * p_ratio)
        else:
            my = -r0 * fz * k("LMY") * base
        my = my * np.clip(vx / 0.1, -1.0, 1.0)

        keep = np.where(lifted, 0.0, fade)
        forces = np.stack([fx * keep, fy * mirror * keep, mz * mirror * keep, my * keep], -1)
        factors = np.stack([kxk, kya, bx, np.full_like(fz, cx), dx, ex, by,
                            np.full_like(fz, cy), dy, ey, shx, svx, shy, svy], -1)
        return forces, np.where(lifted[..., None], 0.0, factors)

    def relaxation(self, fz):
        k = self.k
        fz = np.asarray(fz, dtype=float)
        if self.use_limits:
            fz = np.clip(fz, max(self.c.get("FZMIN", 0.0), 0.0), self.c.get("FZMAX", math.inf))
        fz = np.maximum(fz, 0.0)
        fnomin, r0 = k("FNOMIN"), k("UNLOADED_RADIUS")
        fz0 = fnomin * k("LFZO")
        dfz = (fz - fz0) / fz0
        dpi = self.dpi
        kxk = (fz * (k("PKX1") + k("PKX2") * dfz) * np.exp(k("PKX3") * dfz)
               * (1 + k("PPX1") * dpi + k("PPX2") * dpi ** 2) * k("LKX"))
        if "PTX1" in self.c:
            sk = fz * (k("PTX1") + k("PTX2") * dfz) * np.exp(-k("PTX3") * dfz) * r0 / fnomin \
                * k("LSGKP")
        elif "LONGITUDINAL_STIFFNESS" in self.c:
            sk = np.abs(kxk / (k("LONGITUDINAL_STIFFNESS") * (1 + k("PCFX1") * dfz
                                                            + k("PCFX2") * dfz ** 2)
                               * (1 + k("PCFX3") * dpi)))
        else:
            sk = np.full_like(fz, 0.3)
        if "PTY1" in self.c:
            sa = k("PTY1") * np.sin(2 * np.arctan(fz / (k("PTY2") * fz0))) * r0 * k("LFZO") \
                * k("LSGAL")
        elif "LATERAL_STIFFNESS" in self.c:
            if self.v6:
                kya = (k("PKY1") * fz0 * (1 + k("PPY1") * dpi)
                       * np.sin(k("PKY4") * np.arctan(fz / fz0 / (k("PKY2") * (1 + k("PPY2") * dpi))))
                       * k("LKY"))
            else:
                kya = k("PKY1") * fz0 * np.sin(2 * np.arctan(fz / (k("PKY2") * fz0))) * k("LKY")
            sa = np.abs(kya / (k("LATERAL_STIFFNESS") * (1 + k("PCFY1") * dfz
                                                       + k("PCFY2") * dfz ** 2)
                               * (1 + k("PCFY3") * dpi)))
        else:
            sa = np.full_like(fz, 0.5)
        return np.stack([np.maximum(sk, 0.01), np.maximum(sa, 0.01)], -1)


# ------------------------------------------------------------------- the comparison --
def kernel_tyre(tir, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        return MagicFormulaTyre(tir, **kw)


def points(fnomin, seed, n=240):
    """Random inputs covering load fade to overload, both slip signs past the limits,
    camber, rest, low speed, reverse and road friction."""
    rng = np.random.default_rng(seed)
    fz = fnomin * rng.uniform(0.01, 2.6, n)
    fz[:5] = [0.0, -10.0, 0.002 * fnomin, fnomin, 0.5]     # 0.5 N: a wheel just touching
    kappa = rng.uniform(-1.3, 1.3, n)
    alpha = rng.uniform(-0.7, 0.7, n)
    gamma = rng.uniform(-0.2, 0.2, n)
    vx = rng.choice([-25.0, -3.0, -0.6, -0.04, 0.0, 0.03, 0.3, 0.8, 1.2, 7.0, 30.0], n)
    mu = rng.uniform(0.2, 1.3, n)
    side = rng.choice([-1, 1], n)
    kappa[4:8] = 0.0
    alpha[8:12] = 0.0
    gamma[12:16] = 0.0
    return fz, kappa, alpha, gamma, vx, mu, side


def kernel_eval(tyre, pts):
    fz, kappa, alpha, gamma, vx, mu, side = pts
    forces = np.empty((fz.size, 4))
    factors = np.empty((fz.size, 14))
    for i in range(fz.size):
        row = tyre.params_for(int(side[i]))
        args = (float(fz[i]), float(kappa[i]), float(alpha[i]), float(gamma[i]), float(vx[i]),
                float(mu[i]))
        forces[i] = mf_forces(row, *args)
        factors[i] = mf_coefficients(row, *args)
    return forces, factors


def compare(tyre, ref, pts, what):
    fz = ref.k("FNOMIN")
    got, got_c = kernel_eval(tyre, pts)
    want, want_c = ref.evaluate(*pts)
    scale = np.array([fz, fz, fz * ref.k("UNLOADED_RADIUS"), fz * ref.k("UNLOADED_RADIUS")])
    err = np.abs(got - want) / scale
    worst = np.unravel_index(np.argmax(err), err.shape)
    assert err.max() < 1e-9, (what, worst, got[worst[0]], want[worst[0]],
                              [float(p[worst[0]]) for p in pts])
    assert np.all(np.isfinite(got))
    # the factors are reported in the file's own side frame: compare where the side is the
    # file's (both evaluated at the same mirrored, clipped inputs)
    np.testing.assert_allclose(got_c, want_c, rtol=1e-9, atol=1e-9 * fz, err_msg=what)
    assert np.abs(want[:, :3]).max() > 0.1 * fz          # the points are not trivial


POPULATE = {
    # every optional coefficient, nonzero (small enough to keep the curves regular)
    "PDX3": 2.0, "PEX3": 0.1, "PEX4": 0.05, "PDY3": 1.5, "PEY3": 0.2, "PEY4": -1.1,
    "PKY3": 0.4, "PVY3": -0.2, "PVY4": 0.3, "RHY2": 0.004, "RVY1": 0.03, "RVY2": -0.02,
    "RVY3": -0.1, "RVY4": 12.0, "RVY5": 1.8, "RVY6": 4.0, "QSY2": 0.002, "QSY3": 0.0004,
    "QSY4": 0.0002, "QBZ4": 0.5, "QBZ5": -0.3, "QBZ10": 0.2, "QDZ3": 0.4, "QDZ4": -1.5,
    "QDZ8": -0.05, "QDZ9": 0.02, "QEZ3": 0.1, "QEZ5": 0.6, "QHZ3": 0.05, "QHZ4": -0.02,
    "SSZ1": 0.01, "SSZ2": -0.03, "SSZ3": 0.2, "SSZ4": -0.1, "PHY3": 0.02,
    "PEY5": -2.0, "PKY5": 1.2, "PKY6": -0.7, "PKY7": -0.2, "RBX3": 30.0, "RBY4": 20.0,
    "QDZ10": 0.1, "QDZ11": -0.2, "QSY5": 0.002, "QSY6": 0.001, "QSY7": 0.9, "QSY8": -0.4,
    "PPX1": -0.3, "PPX2": 0.2, "PPX3": -0.1, "PPX4": 0.05, "PPY1": 0.4, "PPY2": 0.9,
    "PPY3": -0.1, "PPY4": 0.2, "PPY5": -0.3, "PPZ1": 0.3, "PPZ2": -0.4,
    "PCFX1": 0.1, "PCFX2": -0.05, "PCFX3": 0.2, "PCFY1": 0.15, "PCFY2": 0.05, "PCFY3": -0.1,
    "PHX1": 0.002, "PHX2": -0.001, "PVX1": 0.01, "PVX2": -0.005, "RHX1": 0.003,
    # scaling factors away from 1 (LMUV switches the slip-speed decay on)
    "LFZO": 1.15, "LCX": 1.05, "LMUX": 0.9, "LEX": 0.8, "LKX": 1.2, "LHX": 1.3, "LVX": 0.7,
    "LGAX": 0.8, "LCY": 0.95, "LMUY": 1.1, "LEY": 0.9, "LKY": 0.85, "LHY": 1.4, "LVY": 0.6,
    "LGAY": 1.3, "LTR": 1.2, "LRES": 0.8, "LGAZ": 0.7, "LXAL": 1.1, "LYKA": 0.9, "LVYKA": 1.3,
    "LS": 1.5, "LKYC": 0.8, "LKZC": 1.2, "LMY": 1.4, "LMUV": 1.0, "LSGKP": 1.1, "LSGAL": 0.9,
    # a low-speed range other than 1 m/s, so that the fade's argument |vx| / VXLOW shows
    "VXLOW": 2.5,
}


def populated(name):
    """The file with every POPULATE key set (both in the kernel's TirFile and the
    reference's dict; 6.x-only keys have no effect on a 5.2 file, and PHY3 none on 6.x)."""
    c = read_coefficients(FILES[name])
    tir = read_tir(FILES[name]).with_values(POPULATE)
    c.update(POPULATE)
    return c, tir


@pytest.mark.parametrize("name", list(FILES))
@pytest.mark.parametrize("use_limits", [True, False])
def test_kernel_equals_the_reference_on_the_files(name, use_limits):
    c = read_coefficients(FILES[name])
    tyre = kernel_tyre(FILES[name], use_limits=use_limits)
    compare(tyre, Reference(c, use_limits), points(c["FNOMIN"], 1), (name, use_limits))


@pytest.mark.parametrize("name", list(FILES))
def test_kernel_equals_the_reference_with_every_term_on(name):
    """Every optional coefficient nonzero, every scaling factor away from 1, and for 6.x a
    pressure 15 % above nominal (dpi = 0.15, inside PRESMIN..PRESMAX)."""
    c, tir = populated(name)
    kw = {}
    if version_of(c) != "5.2":
        kw["inflation_pressure"] = 1.15 * c["NOMPRES"]
    tyre = kernel_tyre(tir, **kw)
    ref = Reference(c, pressure=kw.get("inflation_pressure"))
    compare(tyre, ref, points(c["FNOMIN"], 2), name)
    free = kernel_tyre(tir, use_limits=False, **kw)
    compare(free, Reference(c, False, kw.get("inflation_pressure")), points(c["FNOMIN"], 3),
            (name, "no limits"))


def test_asymmetric_limits_mirror_and_load_range():
    """A made-up range on a LEFT file used on a right wheel: kappa in [-0.2, 0.3], alpha in
    [-0.1, 0.25], gamma in [-0.03, 0.06], Fz in [900, 5000] N, all crossed by the points."""
    lim = {"KPUMIN": -0.2, "KPUMAX": 0.3, "ALPMIN": -0.1, "ALPMAX": 0.25, "CAMMIN": -0.03,
           "CAMMAX": 0.06, "FZMIN": 900.0, "FZMAX": 5000.0}
    c = read_coefficients(SEDAN_TIR)
    c.update(lim)
    tyre = kernel_tyre(read_tir(SEDAN_TIR).with_values(lim))
    compare(tyre, Reference(c), points(c["FNOMIN"], 4), "limits")
    rep = tyre.limits_report(7000.0, 0.5, 0.2, 0.05, side=-1)
    # on the right wheel the file's alpha range [-0.1, 0.25] reads [-0.25, 0.1]
    assert rep["alpha"]["min"] == -0.25 and rep["alpha"]["max"] == 0.1
    assert rep["gamma"]["min"] == -0.06 and rep["gamma"]["max"] == 0.03
    assert rep["clipped"] == ["fz", "kappa", "alpha", "gamma"]
    assert rep["fz"]["used"] == 5000.0 and rep["kappa"]["used"] == 0.3
    assert rep["alpha"]["used"] == 0.1 and rep["gamma"]["used"] == 0.03
    low = tyre.limits_report(450.0, 0.0, 0.0, 0.0, side=1)
    assert low["clipped"] == ["fz"] and low["fz"]["used"] == 900.0
    assert low["fz"]["note"] == ("forces evaluated at FZMIN = 900.0 N and scaled by "
                                 "Fz/FZMIN")
    # on the file's own (left) side the ranges are the file's
    own = tyre.limits_report(3000.0, 0.0, 0.2, -0.05, side=1)
    assert (own["alpha"]["min"], own["alpha"]["max"]) == (-0.1, 0.25)
    assert (own["gamma"]["min"], own["gamma"]["max"]) == (-0.03, 0.06)
    assert own["clipped"] == ["gamma"] and own["gamma"]["used"] == -0.03
    assert own["fz"] == {"value": 3000.0, "used": 3000.0, "min": 900.0, "max": 5000.0,
                         "clipped": False}
    assert own["gamma"]["value"] == -0.05 and own["gamma"]["clipped"] is True
    # the FZMIN note only strictly between 0 and FZMIN; a wheel off the ground (0 N) is not
    # clipped; 0.5 N is
    for fz, note in ((0.0, False), (0.5, True), (899.0, True), (900.0, False), (3000.0, False)):
        r = tyre.limits_report(fz, 0.0, 0.0, 0.0)
        assert ("note" in r["fz"]) is note, fz
        assert r["fz"]["used"] == (fz if fz == 0.0 or fz >= 900.0 else 900.0), fz
    lifted = tyre.limits_report(-5.0, 0.0, 0.0, 0.0)
    assert lifted["fz"]["used"] == -5.0 and lifted["clipped"] == [] and "note" not in lifted["fz"]
    free = kernel_tyre(read_tir(SEDAN_TIR).with_values(lim), use_limits=False)
    assert free.limits_report(7000.0, 0.5, 0.2, 0.05)["clipped"] == []
    with pytest.raises(TirError, match=r"KPUMIN = 0.5 exceeds KPUMAX = 0.3"):
        kernel_tyre(read_tir(SEDAN_TIR).with_values(dict(lim, KPUMIN=0.5)))


@pytest.mark.parametrize("name", list(FILES))
def test_relaxation_lengths_equal_the_reference(name):
    fz = np.array([-0.1, 0.0, 50.0, 0.3, 0.8, 1.0, 1.7, 3.0]) * read_coefficients(FILES[name])[
        "FNOMIN"]
    for c, tir in ((read_coefficients(FILES[name]), read_tir(FILES[name])), populated(name)):
        for limits in (True, False):
            kw = {"inflation_pressure": 1.1 * c["NOMPRES"]} if version_of(c) != "5.2" else {}
            tyre = kernel_tyre(tir, use_limits=limits, **kw)
            want = Reference(c, limits, kw.get("inflation_pressure")).relaxation(fz)
            got = np.array([mf_relaxation(tyre.params_for(1), f) for f in fz])
            np.testing.assert_allclose(got, want, rtol=1e-12, err_msg=(name, limits))
            np.testing.assert_allclose(tyre.relaxation_lengths(fz), want, rtol=1e-12)


def test_relaxation_sources_and_defaults():
    """Which formula each file gets, and the warning and defaults without relaxation data."""
    assert kernel_tyre(MF52).relaxation_source == {"kappa": "PTX1..PTX3", "alpha": "PTY1..PTY2"}
    assert kernel_tyre(MF61).relaxation_source == {
        "kappa": "Kxk / LONGITUDINAL_STIFFNESS", "alpha": "|Kya| / LATERAL_STIFFNESS"}
    with pytest.warns(UserWarning, match=r"mfpy_pacejka_tir52.tir: no relaxation data "
                                          r"\(PTX\*/PTY\* or LONGITUDINAL_/LATERAL_STIFFNESS\): "
                                          r"relaxation lengths default 0.3 m / default 0.5 m"):
        t = MagicFormulaTyre(MFPY)
    assert t.relaxation_source == {"kappa": "default 0.3 m", "alpha": "default 0.5 m"}
    # one direction with data, the other without: the warning names the default one
    only_k = read_tir(MF61).with_values(remove=("LATERAL_STIFFNESS",))
    with pytest.warns(UserWarning, match=r"Kxk / LONGITUDINAL_STIFFNESS / default 0.5 m"):
        t = MagicFormulaTyre(only_k)
    assert t.relaxation_lengths([6752.0])[0, 1] == 0.5
    only_a = read_tir(MF61).with_values(remove=("LONGITUDINAL_STIFFNESS",))
    with pytest.warns(UserWarning, match=r"default 0.3 m / \|Kya\| / LATERAL_STIFFNESS"):
        MagicFormulaTyre(only_a)
    with pytest.raises(TirError, match=r"PTY2 = 0 \(division by zero\)"):
        kernel_tyre(read_tir(MF52).with_values(PTY2=0.0))
    with pytest.raises(TirError, match=r"missing PTY2 .*needed by the relaxation length "
                                       r"\(with PTY1\)"):
        kernel_tyre(read_tir(MF52).with_values(remove=("PTY2",)))


# ------------------------------------------------------------------- the tyre object --
def test_pressure_input_and_its_errors():
    c = read_coefficients(MF61)
    assert kernel_tyre(MF61).inflation_pressure == c["INFLPRES"]
    assert kernel_tyre(MF61, inflation_pressure=2.3e5).inflation_pressure == 2.3e5
    assert kernel_tyre(MF61, inflation_pressure=1.0e5).inflation_pressure == c["PRESMIN"]
    assert kernel_tyre(MF61, inflation_pressure=1.0e5, use_limits=False).inflation_pressure \
        == 1.0e5
    no_infl = read_tir(MF61).with_values(remove=("INFLPRES",))
    assert kernel_tyre(no_infl).inflation_pressure == c["NOMPRES"]
    with pytest.raises(TirError, match=r"inflation pressure -5.0 Pa must be > 0"):
        kernel_tyre(MF61, inflation_pressure=-5.0, use_limits=False)
    with pytest.raises(TirError, match=r"line \d+: NOMPRES = 0.0 must be > 0"):
        kernel_tyre(read_tir(MF61).with_values(NOMPRES=0.0))
    with pytest.raises(TirError, match=r"MF 5.2 has no pressure dependence; "
                                       r"inflation_pressure cannot be set"):
        kernel_tyre(MF52, inflation_pressure=2e5)
    assert kernel_tyre(MF52).inflation_pressure == read_tir(MF52).get("INFLPRES")


@pytest.mark.parametrize("key", ["FNOMIN", "UNLOADED_RADIUS", "LONGVL", "VXLOW", "LFZO",
                                 "WIDTH", "VERTICAL_STIFFNESS"])
def test_positive_keys_are_checked(key):
    with pytest.raises(TirError, match=rf": {key} = 0.0 must be > 0"):
        kernel_tyre(read_tir(MF52).with_values({key: 0.0}))


def test_file_rules():
    with pytest.raises(TirError, match=r"PKY2 = 0 \(division by zero in Kya\)"):
        kernel_tyre(read_tir(MF61).with_values(PKY2=0.0))
    with pytest.raises(TirError, match=r"TYRESIDE = 'UP'; valid: 'LEFT', 'RIGHT'"):
        kernel_tyre(read_tir(MF61).with_values(TYRESIDE="UP"))
    t = kernel_tyre(read_tir(MF61).with_values(remove=("TYRESIDE",)))
    assert t.tyre_side == "LEFT"
    assert kernel_tyre(read_tir(MF61).with_values(TYRESIDE=" right ")).tyre_side == "RIGHT"
    with pytest.raises(TirError, match=r"missing PCX1 in section \[LONGITUDINAL_COEFFICIENTS\] "
                                       r"\(needed by MF 5.2\)"):
        kernel_tyre(read_tir(MF52).with_values(remove=("PCX1",)))
    with pytest.raises(ValueError, match=r"side = 2: must be \+1 \(left\) or -1 \(right\)"):
        kernel_tyre(MF52).params_for(2)
    with pytest.raises(TirError, match=r"ALPMIN = 0.3 exceeds ALPMAX = 0.2"):
        kernel_tyre(read_tir(MFPY).with_values(ALPMIN=0.3))
    # a negative FZMIN acts as 0 (no fade); a missing range means no limit
    t = kernel_tyre(read_tir(MFPY).with_values(FZMIN=-100.0))
    assert t.limits["fz"] == (0.0, read_tir(MFPY).number("FZMAX"))
    t = kernel_tyre(read_tir(MFPY).with_values(remove=("KPUMIN", "KPUMAX")))
    assert t.limits["kappa"] == (-math.inf, math.inf)


def test_attributes_describe_and_coefficients():
    c = read_coefficients(SEDAN_TIR)
    t = kernel_tyre(SEDAN_TIR)
    ref = Reference(c)
    assert (t.unloaded_radius, t.width, t.vertical_stiffness, t.vertical_damping) == (
        c["UNLOADED_RADIUS"], c["WIDTH"], c["VERTICAL_STIFFNESS"], c["VERTICAL_DAMPING"])
    assert t.fnomin == c["FNOMIN"] and t.version == "6.1" and t.use_limits is True
    assert t.vertical_damping_source == "file"
    nodamp = kernel_tyre(read_tir(SEDAN_TIR).with_values(remove=("VERTICAL_DAMPING",)))
    assert nodamp.vertical_damping == DEFAULT_VERTICAL_DAMPING
    assert nodamp.vertical_damping_source == "default (VERTICAL_DAMPING absent)"
    _, factors = ref.evaluate(c["FNOMIN"], 0.0, 0.0, 0.0, 20.0)
    names = ("Kxk", "Kya", "Bx", "Cx", "Dx", "Ex", "By", "Cy", "Dy", "Ey", "SHx", "SVx", "SHy",
             "SVy")
    co = t.coefficients(c["FNOMIN"])
    for n, v in zip(names, factors):
        assert co[n] == pytest.approx(float(v), rel=1e-12, abs=1e-12), n
    co2 = t.coefficients(3000.0, kappa=0.1, alpha=-0.05, gamma=0.02, vx=0.4, mu=0.7, side=-1)
    _, f2 = ref.evaluate(3000.0, 0.1, -0.05, 0.02, 0.4, 0.7, -1)
    for n, v in zip(names, f2):
        assert co2[n] == pytest.approx(float(v), rel=1e-12, abs=1e-12), n
    # the defaults are zero slip and camber at 20 m/s, mu = 1, left wheel: with the slip-speed
    # decay (LMUV) and the kappa-sign term (PEX4) on, any other slip would show
    cp, tp = populated("sedan61")
    pop = kernel_tyre(tp)
    _, fp = Reference(cp).evaluate(3500.0, 0.0, 0.0, 0.0, 20.0)
    for n, v in zip(names, fp):
        assert pop.coefficients(3500.0)[n] == pytest.approx(float(v), rel=1e-12, abs=1e-12), n
    d = t.describe()
    assert d["version"] == "MF 6.1" and d["file"] == str(SEDAN_TIR) and d["tyre_side"] == "LEFT"
    assert d["fnomin_N"] == c["FNOMIN"] and d["width_m"] == c["WIDTH"]
    assert d["kxk_N"] == co["Kxk"] and d["kya_N_per_rad"] == co["Kya"]
    assert d["mux_peak"] == co["Dx"] / c["FNOMIN"] and d["muy_peak"] == co["Dy"] / c["FNOMIN"]
    assert d["relaxation_lengths_m"] == tuple(ref.relaxation([c["FNOMIN"]])[0])
    assert d["relaxation_source"] == t.relaxation_source
    assert d["use_limits"] is True and d["inflation_pressure_Pa"] == c["INFLPRES"]
    assert d["vertical_damping_source"] == "file" and d["model"] == "magic_formula"
    assert d["omitted"] == "Mx (overturning moment), turn slip, parking torque"
    assert MagicFormulaTyre.from_file(SEDAN_TIR, use_limits=False).use_limits is False


def test_benchmark_kernel_reports_times():
    r = benchmark_kernel(kernel_tyre(MF52), n=20, n_python=5)
    assert r["version"] == "5.2" and r["python_s"] > 0
    assert set(r) == {"compiled_s", "python_s", "jit_enabled", "version"}
    if r["jit_enabled"]:
        assert r["compiled_s"] > 0
    else:
        assert math.isnan(r["compiled_s"])
    assert benchmark_kernel(n=10, n_python=2)["version"] == "6.1"     # the sedan's own file


def test_vehicle_file_magic_formula_and_its_tyre_file(tmp_path):
    """tyre.model = "magic_formula" takes the vehicle file's tyre.file, relative to the
    vehicle file's folder: the sedan's own sedan.tir, and a third-party file copied beside a
    vehicle file of one's own; the forces are the reference's of that file."""
    from vehicle import paths
    from vehicle.params import load_preset, load_vehicle
    from vehicle.tyres import make_tyre

    pts = points(4000.0, 5, n=40)
    t = make_tyre(load_preset("sedan", {"tyre.model": "magic_formula"}))
    compare(t, Reference(read_coefficients(SEDAN_TIR)), pts, "sedan preset")
    (tmp_path / "other.tir").write_bytes(MF52.read_bytes())
    car = (paths.presets_dir() / "sedan.toml").read_text().replace(
        'model = "fiala"', 'model = "magic_formula"').replace('file = "sedan.tir"',
                                                              'file = "other.tir"')
    (tmp_path / "car.toml").write_text(car)
    t2 = make_tyre(load_vehicle(tmp_path / "car.toml"))
    assert t2.tir.source == str(tmp_path / "other.tir")
    c = read_coefficients(MF52)
    compare(t2, Reference(c), points(c["FNOMIN"], 6, n=40), "own vehicle file")


def test_nearly_frictionless_road():
    """mu = 1e-7: the peaks are a few mN and the B factors' denominators C D are far below 1,
    where the 1e-6 guard of the docs matters; kernel and reference agree relative to the
    forces themselves (1e-9)."""
    for name in FILES:
        c = read_coefficients(FILES[name])
        tyre = kernel_tyre(FILES[name], use_limits=False)
        fz, kappa, alpha, gamma, vx, _, side = points(c["FNOMIN"], 7, n=40)
        fz = np.abs(fz) + 100.0
        pts = (fz, kappa, alpha, gamma, np.full(40, 20.0), np.full(40, 1e-7), side)
        got, _ = kernel_eval(tyre, pts)
        want, _ = Reference(c, False).evaluate(*pts)
        scale = np.abs(want[:, :2]).max()
        assert 0 < scale < 1.0
        np.testing.assert_allclose(got[:, :2], want[:, :2], rtol=1e-9, atol=1e-9 * scale)
        # Mz: the trail's Bt divides by LMUY* floored at 1e-6 (here 1e-7): the residual
        # moment and s Fx stay, so compare it relative to its own size
        mz = np.abs(want[:, 2]).max()
        np.testing.assert_allclose(got[:, 2], want[:, 2], rtol=1e-9, atol=1e-9 * mz)


def test_combined_slip_shift_of_one():
    """RHX1 = 1 (and RHY1 = 1): Gxa divided by its value at the shift, which is not 1."""
    c = read_coefficients(MF61)
    c.update(RHX1=1.0, RHY1=1.0)
    tyre = kernel_tyre(read_tir(MF61).with_values(RHX1=1.0, RHY1=1.0))
    compare(tyre, Reference(c), points(c["FNOMIN"], 8, n=60), "shift 1")


def test_optional_pressure_and_relaxation_keys_absent_or_different():
    """A 6.x file without PRESMIN/PRESMAX (no pressure clip), with INFLPRES off nominal, or
    without QSY8 / PCFX* / PCFY* (they act as 0); a 5.2 file reports its INFLPRES as given;
    NOMPRES and a pressure need only be > 0."""
    c0 = read_coefficients(MF61)
    base = read_tir(MF61)
    free = kernel_tyre(base.with_values(remove=("PRESMIN", "PRESMAX")), inflation_pressure=1e6)
    assert free.inflation_pressure == 1e6
    assert kernel_tyre(MF61, inflation_pressure=1e6).inflation_pressure == c0["PRESMAX"]
    off = base.with_values(INFLPRES=1.1 * c0["NOMPRES"])
    assert kernel_tyre(off).inflation_pressure == pytest.approx(1.1 * c0["NOMPRES"], rel=1e-15)
    c = dict(c0, INFLPRES=1.1 * c0["NOMPRES"])
    compare(kernel_tyre(off), Reference(c), points(c["FNOMIN"], 9, n=40), "INFLPRES")
    drop = ("QSY8", "PCFX1", "PCFX2", "PCFX3", "PCFY1", "PCFY2", "PCFY3")
    cd = {k: v for k, v in c0.items() if k not in drop}
    t = kernel_tyre(base.with_values(remove=drop), inflation_pressure=1.2 * c0["NOMPRES"])
    ref = Reference(cd, pressure=1.2 * c0["NOMPRES"])
    compare(t, ref, points(c0["FNOMIN"], 10, n=40), "absent keys")
    fz = np.array([3000.0, 6752.0, 9000.0])
    np.testing.assert_allclose(t.relaxation_lengths(fz), ref.relaxation(fz), rtol=1e-12)
    tiny = kernel_tyre(base.with_values(NOMPRES=0.5, INFLPRES=0.5, PRESMIN=0.1, PRESMAX=1.0))
    assert tiny.inflation_pressure == 0.5
    assert kernel_tyre(MF61, inflation_pressure=0.5, use_limits=False).inflation_pressure == 0.5
    with pytest.raises(TirError, match=r"inflation pressure 0.0 Pa must be > 0"):
        kernel_tyre(MF61, inflation_pressure=0.0, use_limits=False)
    assert kernel_tyre(read_tir(MF52).with_values(INFLPRES=2.1e5)).inflation_pressure == 2.1e5


@pytest.mark.parametrize("drop,named,other", [("PTX3", "PTX3", "PTX1"), ("PTX1", "PTX1", "PTX2"),
                                              ("PTY1", "PTY1", "PTY2")])
def test_a_partial_relaxation_group_is_refused(drop, named, other):
    with pytest.raises(TirError, match=rf"missing {named} in section \[[A-Z_]+\] \(needed by "
                                       rf"the relaxation length \(with {other}\)\)"):
        kernel_tyre(read_tir(MF52).with_values(remove=(drop,)))


def test_pty2_error_names_the_line():
    with pytest.raises(TirError, match=r"tir, line \d+: PTY2 = 0 \(division by zero\)"):
        kernel_tyre(read_tir(MF52).with_values(PTY2=0.0))


def test_capped_curvatures_degenerate_ranges_and_absent_optional_terms():
    """Combined-slip curvatures above 1 (REX1, REY1) and a pure-slip PEY1 above 1 are capped
    as the reference caps them, also in the zero-camber side force of the 6.x aligning
    moment; a range with CAMMIN = CAMMAX is allowed; absent optional terms and an absent LFZO
    act as 0 and 1."""
    caps = {"REX1": 1.4, "REY1": 1.3, "PEY1": 2.5}
    for path in (MF61, MF52):
        c = dict(read_coefficients(path), **caps)
        compare(kernel_tyre(read_tir(path).with_values(caps)), Reference(c),
                points(c["FNOMIN"], 11, n=60), ("caps", path.name))
    flat = kernel_tyre(read_tir(MF61).with_values(CAMMIN=0.0, CAMMAX=0.0))
    assert flat.limits["gamma"] == (0.0, 0.0)
    drop = ("PDX3", "PEX4", "PDY3", "QBZ10", "LFZO")
    c = {k: v for k, v in read_coefficients(MF52).items() if k not in drop}
    t = kernel_tyre(read_tir(MF52).with_values(remove=drop))
    compare(t, Reference(c), points(c["FNOMIN"], 12, n=60), "absent optional terms")


def test_messages_name_the_file_and_line():
    with pytest.raises(TirError, match=r"sedan.tir, line \d+: PKY2 = 0 \(division by zero in "
                                       r"Kya\)"):
        kernel_tyre(read_tir(SEDAN_TIR).with_values(PKY2=0.0))
    with pytest.raises(TirError, match=r"sedan.tir, line \d+: TYRESIDE = 'UP'; valid"):
        kernel_tyre(read_tir(SEDAN_TIR).with_values(TYRESIDE="UP"))
    with pytest.raises(TirError, match=r"^.*mfeval_MagicFormula61_Parameters.tir: inflation "
                                       r"pressure -1.0 Pa must be > 0$"):
        kernel_tyre(MF61, inflation_pressure=-1.0, use_limits=False)
    with pytest.raises(TirError, match=r"^.*mfeval_MagicFormula52_Parameters.tir: MF 5.2 has no "
                                       r"pressure dependence"):
        kernel_tyre(MF52, inflation_pressure=2e5)

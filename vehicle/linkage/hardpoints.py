"""Suspension hardpoints: one TOML file per suspension, the LEFT corner, mirrored in code.

Frame of the files (the vehicle's design-position frame, ISO 8855 axes, metres;
signs: vehicle.conventions): origin on the ground plane at design ride height, under the
axle line, on the vehicle centreline; x forward, y left, z up. The right corner is the
mirror image y -> -y (:meth:`Hardpoints.for_side`); nothing about the right side is stored.

A file has ``[meta]`` (``name``, ``type``: ``"double_wishbone"`` or ``"mcpherson"``,
``axle``: ``"front"`` or ``"rear"`` -- the frame's origin is under that axle line --,
``description``, ``source``), ``[wheel]`` (``centre``: the wheel centre at design position;
the spin axis is +y there, i.e. zero static camber and toe, like the equivalent car of
vehicle/build.py), ``[hardpoints]`` (the points below, each ``[x, y, z]``) and ``[mass]``
(kg of the linkage bodies; the wheel's mass and spin inertia come from the vehicle file)
and, optionally, ``[compliance]``: the axial stiffness [N/m] of the links that the car
models as springs (vehicle.linkage.build, ``compliant=True``) -- ``tie_rod`` (the tie rod or
toe link with its joints and, in front, the steering system behind it), ``upper_link``
(each leg of a double wishbone's upper arm with its bushings in series) and ``lower_link``
(each leg of a MacPherson's lower arm) -- and
``damping_time`` [s], the links' damping c = damping_time * k. Without the section, or for
a link it does not name, the link is rigid (a MuJoCo equality).

Points (``B`` fixed to the body, ``A`` on an arm, ``U`` on the upright/knuckle, ``S`` on the
strut rod):

* both: ``lower_arm_front``, ``lower_arm_rear`` (B, the lower arm's pivot axis),
  ``lower_ball`` (A/U, lower ball joint), ``tie_rod_inner`` (B, the tie rod's inner ball
  joint; on a rear axle the toe link's), ``tie_rod_outer`` (U, steering or toe arm),
  ``spring_lower``, ``spring_upper`` (the coil-over's seats), ``arb_link`` (A, where an
  anti-roll-bar drop link would attach);
* double wishbone: ``upper_arm_front``, ``upper_arm_rear`` (B), ``upper_ball`` (A/U);
  ``spring_lower`` on the lower arm, ``spring_upper`` on the body;
* MacPherson: ``strut_top`` (B, centre of the top mount, the upper end of the steering
  axis), ``strut_lower`` (U, a second point of the strut's slide axis), ``spring_upper``
  (S) and ``spring_lower`` (U), both on the strut axis.

The steering (kingpin) axis runs from ``lower_ball`` to ``upper_ball`` (double wishbone) or
``strut_top`` (MacPherson): :meth:`Hardpoints.kingpin`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from vehicle import paths
from vehicle.userio import InputError, read_toml, token

DOUBLE_WISHBONE = "double_wishbone"
MCPHERSON = "mcpherson"
TYPES = (DOUBLE_WISHBONE, MCPHERSON)

_COMMON = ("lower_arm_front", "lower_arm_rear", "lower_ball", "tie_rod_inner",
           "tie_rod_outer", "spring_lower", "spring_upper", "arb_link")
POINTS: dict[str, tuple[str, ...]] = {
    DOUBLE_WISHBONE: _COMMON + ("upper_arm_front", "upper_arm_rear", "upper_ball"),
    MCPHERSON: _COMMON + ("strut_top", "strut_lower"),
}
MASSES: dict[str, tuple[str, ...]] = {
    DOUBLE_WISHBONE: ("upright", "lower_arm", "upper_arm"),
    MCPHERSON: ("upright", "lower_arm", "strut"),
}
AXLES = ("front", "rear")
#: the shipped hardpoint files (vehicle/presets/hardpoints/<name>.toml) by (axle, type)
SHIPPED = {("front", DOUBLE_WISHBONE): "sedan_dw_front",
           ("front", MCPHERSON): "sedan_mcpherson_front",
           ("rear", DOUBLE_WISHBONE): "sedan_dw_rear"}
ON_AXIS_TOLERANCE = 1e-3   # m, MacPherson spring seats must lie on the strut axis


class HardpointError(InputError):
    """A hardpoint file is missing a point, has an unknown key or an impossible geometry."""


@dataclass(frozen=True)
class Hardpoints:
    """The hardpoints of one suspension, for the LEFT corner (see the module docstring)."""

    name: str
    type: str
    axle: str
    wheel_centre: np.ndarray
    points: dict[str, np.ndarray]
    masses: dict[str, float]
    description: str = ""
    source: str = ""
    path: Path | None = None
    side: int = 1
    extra: dict = field(default_factory=dict)
    compliance: dict = field(default_factory=dict)   # [compliance], see the module docstring

    def __getitem__(self, key: str) -> np.ndarray:
        return self.points[key]

    @property
    def loaded_radius(self) -> float:
        """Wheel-centre height above the ground at design position [m]."""
        return float(self.wheel_centre[2])

    @property
    def contact(self) -> np.ndarray:
        """Design contact point: under the wheel centre (zero static camber)."""
        return np.array([self.wheel_centre[0], self.wheel_centre[1], 0.0])

    def kingpin(self) -> tuple[np.ndarray, np.ndarray]:
        """(lower, upper) points of the steering axis at design position."""
        upper = "upper_ball" if self.type == DOUBLE_WISHBONE else "strut_top"
        return self.points["lower_ball"], self.points[upper]

    def for_side(self, side: int) -> "Hardpoints":
        """The same suspension for ``side`` (+1 left, -1 right): y mirrored for the right."""
        if side not in (1, -1):
            raise ValueError("side must be +1 (left) or -1 (right)")
        if side == self.side:
            return self
        m = np.array([1.0, -1.0, 1.0])
        return Hardpoints(self.name, self.type, self.axle, self.wheel_centre * m,
                          {k: v * m for k, v in self.points.items()}, dict(self.masses),
                          self.description, self.source, self.path, -self.side, self.extra,
                          dict(self.compliance))


def hardpoints_path(name_or_path: str | Path) -> Path:
    """A shipped file by name (``sedan_dw_front``) or by type (``double_wishbone``: the
    front one), or a path to a TOML file."""
    text = str(name_or_path)
    if ("front", text) in SHIPPED:
        text = SHIPPED[("front", text)]
    candidate = Path(text)
    if candidate.suffix == ".toml":
        return candidate
    return paths.hardpoints_dir() / f"{text}.toml"


def load_hardpoints(name_or_path: str | Path) -> Hardpoints:
    """Read and check a hardpoint file (left corner)."""
    path = hardpoints_path(name_or_path)
    raw, _ = read_toml(path, "hardpoint file", HardpointError)
    return from_dict(raw, path)


def _vec(val, where: str) -> np.ndarray:
    """A point [x, y, z] [m], finite and within 5 m of the origin."""
    ok = isinstance(val, list) and len(val) == 3 and all(
        isinstance(c, (int, float)) and not isinstance(c, bool) and math.isfinite(c)
        and abs(c) <= 5.0 for c in val)
    if not ok:
        raise HardpointError(f"{where} must be [x, y, z] in metres (finite, within 5 m), got "
                             f"{token(val)}")
    return np.asarray(val, dtype=float)


def from_dict(raw: dict, path: Path | None = None) -> Hardpoints:
    where = str(path) if path else "<hardpoints>"
    unknown = set(raw) - {"meta", "wheel", "hardpoints", "mass", "compliance"}
    if unknown:
        raise HardpointError(f"{where}: unknown section(s) {sorted(unknown)}")
    for sec, val in raw.items():
        if not isinstance(val, dict):
            raise HardpointError(f"{where}: [{sec}] must be a table, not {token(val)}")
    meta = raw.get("meta", {})
    kind = meta.get("type")
    if kind not in TYPES:
        raise HardpointError(f"{where}: meta.type = {kind!r} is not one of {TYPES}")
    axle = meta.get("axle")
    if axle not in AXLES:
        raise HardpointError(f"{where}: meta.axle = {axle!r} is not one of {AXLES}")
    wc = _vec(raw.get("wheel", {}).get("centre"), f"{where}: wheel.centre")
    given = raw.get("hardpoints", {})
    needed = POINTS[kind]
    missing = [k for k in needed if k not in given]
    if missing:
        raise HardpointError(f"{where}: [hardpoints] is missing {missing} ({kind})")
    extra = sorted(set(given) - set(needed))
    if extra:
        raise HardpointError(f"{where}: unknown hardpoint(s) {extra} for {kind}; "
                             f"valid: {', '.join(needed)}")
    pts = {k: _vec(given[k], f"{where}: hardpoints.{k}") for k in needed}
    mass_raw = raw.get("mass", {})
    masses = {}
    unknown = sorted(set(mass_raw) - set(MASSES[kind]))
    if unknown:
        raise HardpointError(f"{where}: unknown mass(es) {unknown} for {kind}; valid: "
                             f"{', '.join(MASSES[kind])}")
    for k in MASSES[kind]:
        v = mass_raw.get(k)
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not 0 < v <= 500:
            raise HardpointError(f"{where}: mass.{k} = {token(v)} must be a number in (0, 500] "
                                 "(kg)")
        masses[k] = float(v)
    compliance = _compliance(raw.get("compliance", {}), kind, where)
    hp = Hardpoints(str(meta.get("name", path.stem if path else "hardpoints")), kind, axle, wc, pts,
                    masses, str(meta.get("description", "")), str(meta.get("source", "")),
                    path, compliance=compliance)
    _check_geometry(hp, where)
    return hp


COMPLIANT_LINKS = {DOUBLE_WISHBONE: ("tie_rod", "upper_link"),
                   MCPHERSON: ("tie_rod", "lower_link")}
DAMPING_TIME = 2.5e-3      # s, default link damping time c / k (see the shipped files)


def _compliance(sec: dict, kind: str, where: str) -> dict:
    valid = COMPLIANT_LINKS[kind] + ("damping_time",)
    unknown = sorted(set(sec) - set(valid))
    if unknown:
        raise HardpointError(f"{where}: unknown compliance key(s) {unknown} for {kind}; "
                             f"valid: {', '.join(valid)}")
    out = {}
    for k, v in sec.items():
        if not isinstance(v, (int, float)) or isinstance(v, bool) or not 0 < v < math.inf:
            raise HardpointError(f"{where}: compliance.{k} must be a positive number "
                                 f"({'s' if k == 'damping_time' else 'N/m'}), got {v!r}")
        out[k] = float(v)
    if out and "damping_time" not in out:
        out["damping_time"] = DAMPING_TIME
    return out


def _check_geometry(hp: Hardpoints, where: str) -> None:
    if hp.wheel_centre[1] <= 0 or hp.wheel_centre[2] <= 0:
        raise HardpointError(f"{where}: the file describes the LEFT corner: wheel.centre "
                             "needs y > 0 and z > 0")
    for k, p in hp.points.items():
        if p[1] <= 0:
            raise HardpointError(f"{where}: hardpoints.{k} has y <= 0: the file describes "
                                 "the left corner (right = mirror image)")
    lo, up = hp.kingpin()
    if not up[2] > lo[2]:
        raise HardpointError(f"{where}: the upper steering-axis point must lie above "
                             "lower_ball")
    if np.linalg.norm(hp["lower_arm_front"] - hp["lower_arm_rear"]) < 1e-3:
        raise HardpointError(f"{where}: lower_arm_front and lower_arm_rear coincide")
    if hp.type == DOUBLE_WISHBONE:
        if np.linalg.norm(hp["upper_arm_front"] - hp["upper_arm_rear"]) < 1e-3:
            raise HardpointError(f"{where}: upper_arm_front and upper_arm_rear coincide")
    else:
        top, bottom = hp["strut_top"], hp["strut_lower"]
        axis = (top - bottom) / np.linalg.norm(top - bottom)
        for k in ("spring_upper", "spring_lower"):
            r = hp[k] - top
            off = np.linalg.norm(r - np.dot(r, axis) * axis)
            if off > ON_AXIS_TOLERANCE:
                raise HardpointError(f"{where}: hardpoints.{k} is {off * 1000:.1f} mm off the "
                                     "strut axis (strut_top - strut_lower)")


def strut_axis(hp: Hardpoints) -> np.ndarray:
    """Unit vector of the MacPherson strut slide, pointing up (towards the top mount)."""
    d = hp["strut_top"] - hp["strut_lower"]
    return d / np.linalg.norm(d)


__all__ = ["Hardpoints", "HardpointError", "load_hardpoints", "hardpoints_path", "from_dict",
           "strut_axis", "POINTS", "TYPES", "AXLES", "DOUBLE_WISHBONE", "MCPHERSON", "SHIPPED"]

"""The unit of every scalar figure a run reports (``summary.json``, sweeps' summary tables).

A figure's key says its unit by its ending (``_m``, ``_deg_per_g``, ``_kmh``, ...:
:data:`SUFFIXES`, the longest ending first), or, for the figures kept in SI without an
ending, by its name (:data:`NAMED`): ``iso4138.roll_gradient`` is the slope of the roll angle
against lateral acceleration in rad/(m/s^2), and ``iso4138.roll_gradient_deg_per_g`` the
same slope in deg/g (the text's figure: 1 rad/(m/s^2) = 180/pi x g deg/g, g = 9.81 m/s^2 as
vehicle.conventions.GRAVITY, MuJoCo's default); ``g`` as a unit is that value too.
Dimensionless figures have the unit ``1`` (vehicle.results); figures that are not numbers
(flags, names, lists) have none.

:func:`units_of` gives the table that ``summary.json`` carries under ``"units"``; a numeric
figure no rule names is an error in the tests (tests/test_figure_units.py), so a new metric
cannot ship without its unit.
"""
from __future__ import annotations


#: endings of a key and their units, longest first where one ends another
SUFFIXES: tuple[tuple[str, str], ...] = (
    ("_deg_per_g", "deg/g"), ("_deg_per_s", "deg/s"), ("_rad_per_s", "rad/s"),
    ("_m_per_s2", "m/s^2"), ("_m_per_s", "m/s"), ("_gain_per_s", "1/s"), ("_per_s", "1/s"),
    ("_percent", "%"), ("_kmh", "km/h"), ("_deg", "deg"), ("_rad", "rad"), ("_mm", "mm"),
    ("_Nm", "N m"), ("_N", "N"), ("_m", "m"), ("_s", "s"), ("_g", "g"), ("_r2", "1"),
)

#: figures without a unit ending, by the last part of their key (after the last ".")
NAMED: dict[str, str] = {
    # slopes against lateral acceleration, SI (their _deg_per_g twins are the text's)
    "roll_gradient": "rad/(m/s^2)", "side_slip_gradient": "rad/(m/s^2)",
    "understeer_gradient": "rad/(m/s^2)",
    # accelerations and decelerations
    "ay": "m/s^2", "max_ay": "m/s^2", "mfdd": "m/s^2", "mean_deceleration": "m/s^2",
    "demanded_deceleration": "m/s^2", "friction_deceleration": "m/s^2",
    "adhesion_limit_deceleration": "m/s^2", "peak_vertical_acceleration": "m/s^2",
    "lateral_acceleration_steady": "m/s^2",
    # rates and gains (per rad of road-wheel angle)
    "yaw_rate_steady": "rad/s", "yaw_rate_gain": "1/s",
    "lateral_acceleration_gain": "(m/s^2)/rad", "ay_gain": "(m/s^2)/rad",
    # ratios and counts
    "yaw_rate_overshoot": "1", "lateral_acceleration_overshoot": "1", "mu_peak": "1",
    "amplitude_in_a": "1", "understeer_fit_r2": "1", "fit_r2": "1", "realtime_factor": "1",
    "n_points": "1", "n_cones": "1", "n_cones_struck": "1",
    # positions
    "closest_cone": "m",
}
#: figures whose name starts so are ratios
PREFIX_RATIOS = ("min_load_fraction_",)


def unit_of(key: str) -> str | None:
    """The unit of the figure ``key`` (None when no rule names it)."""
    name = key.rsplit(".", 1)[-1]
    if name in NAMED:
        return NAMED[name]
    if name.startswith(PREFIX_RATIOS):
        return "1"
    for ending, unit in SUFFIXES:
        if name.endswith(ending):
            return unit
    return None


def units_of(figures: dict) -> dict[str, str]:
    """``{key: unit}`` for the figures of ``figures`` (a flat summary) that are numbers (or
    lists of numbers, or None where a number could not be had) and that a rule names; a
    number that no rule names gets ``"?"`` (and fails the tests)."""
    out = {}
    for k, v in figures.items():
        unit = unit_of(k)
        numeric = isinstance(v, (int, float)) and not isinstance(v, bool)
        listed = isinstance(v, list) and v and all(
            isinstance(x, (int, float)) and not isinstance(x, bool) for x in v)
        if numeric:
            out[k] = unit or "?"
        elif unit is not None and (v is None or listed):
            out[k] = unit
    return out

"""Quantities derived from a car's parameters, computed in this one place.

Signs and definitions: vehicle.conventions (wheel rates per corner; anti-roll bar rate per
metre of relative left-right travel, adding k_bar t^2 of roll stiffness).

Closed forms used (docs/closed_forms.md):
* quarter car, exact: ms mu w^4 - (ks mu + (ks + kt) ms) w^2 + ks kt = 0 (body and hop);
* half car bounce/pitch with axle ride rates; roll stiffness k_w t^2/2 per axle for springs,
  k_bar t^2 for a bar, tyres k_t t^2/2 in series;
* roll gradient, two figures (:func:`roll_gradients`; both rad per m/s^2 of steady lateral
  acceleration, ISO 8855 signs: a left turn rolls the body positive, right side down):
  - suspension only, the textbook sprung-mass figure ms h' / (K_phi - ms g h'), h' the
    sprung CG height above the roll axis, K_phi the springs and bars (tyres rigid);
  - full, what the MuJoCo car does in a steady turn (ISO 4138):
        dphi/day = (ms h_s + sum_w m_u h_w + sum_w I_w / R_e) / (K*_f + K*_r - g (ms h_s + sum_w m_u h_w))
    The equivalent suspension's slides are fixed to the body and its contact points lie in
    the wheel planes, so body, slides and wheels roll together about the ground line: the
    roll axis is on the ground (h' = h_s), and the unsprung masses (at their wheel-centre
    height h_w = R0 - static tyre deflection) load the slides and springs like the sprung
    mass does, with their lateral inertia (numerator) and their lean over the patches
    (denominator). K*_i = K_phi,i K_t,i / (K_phi,i + K_t,i) puts each axle's tyres
    (K_t,i = k_t t_i^2 / 2) in series with its springs and bar (the body is rigid, so both
    axles roll by the same angle and the moments split by K*). I_w / R_e per wheel is the
    spin gyroscope: a wheel spinning at V / R_e (R_e = R0 - deflection / 3, the kernel's
    effective radius) on a car yawing at r = a_y / V needs the roll moment I_w V r / R_e =
    (I_w / R_e) a_y, which it takes from the body, in the sense of the turn's roll. The
    sums run over the four wheels. Left out as negligible: the sprung body's
    (I_zz - I_yy) r^2 term (< 0.01 %), the upright's inertia. Against ISO 4138 on the
    40 m circle, fitted over 1-4 m/s^2 (tests/test_roll_gradient.py): sedan +0.4 % (also on
    the 100 m circle), compact +0.3 %, van +0.9 %, the sedan without bars +1.8 %; the rest is
    the car's slight roll stiffening towards 4 m/s^2 (terms of second order in the roll), and
    over 1-2 m/s^2 the figure agrees within 0.6 %. Derived for the
    equivalent suspension only: a linkage axle's roll centre and links change the split
    (the full figure is then nan; see vehicle.linkage.kc for its roll centre);
* linear bicycle understeer gradient with the tyres' pneumatic trails t_f, t_r (the aligning
  moments shift each axle's lateral force rearwards by its trail):
  K = (m / L*)((b + t_r) / Cf - (a - t_f) / Cr), L* = a - t_f + b + t_r, a, b from the total
  CG; with zero trails this is (m / L)(b / Cf - a / Cr) of docs/closed_forms.md.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

from vehicle import formulas
from vehicle.conventions import GRAVITY, kmh
from vehicle.formulas import effective_rolling_radius
from vehicle.names import LINKAGE_TYPES
from vehicle.params import VehicleParams
from vehicle.tyres import make_tyre

# How the MuJoCo car lays out each corner's unsprung mass (vehicle/build.py applies these;
# the derived inertias below use them): an upright carrying this fraction of the corner mass
# with a small diagonal inertia, and the wheel carrying the rest with its spin inertia I_y
# and I_y / 2 about the two other axes (a disc).
UPRIGHT_MASS_FRACTION = 0.4
UPRIGHT_INERTIA = 0.1           # kg m^2, each axis
WHEEL_TRANSVERSE_INERTIA = 0.5  # fraction of the spin inertia about x and z


@dataclass(frozen=True)
class AxleDerived:
    """Per-axle derived numbers. Loads in N, rates in N/m, roll stiffness in N m/rad."""

    static_axle_load: float          # total (sprung + unsprung) on the axle
    static_corner_load: float        # total per wheel
    sprung_corner_load: float        # carried by one corner spring
    sprung_corner_mass: float        # kg
    ride_rate: float                 # spring and tyre in series, per corner
    ride_frequency_hz: float         # quarter-car body mode (exact two-mass solution)
    wheel_hop_frequency_hz: float    # quarter-car wheel mode (exact)
    damping_ratio: float             # c / (2 sqrt(k_s m_s)), body mode
    roll_stiffness_springs: float    # k_w t^2 / 2
    roll_stiffness_bar: float        # k_bar t^2
    roll_stiffness: float            # suspension: springs + bar
    roll_stiffness_with_tyres: float # suspension in series with tyres (k_t t^2 / 2)
    static_tyre_deflection: float    # m
    wheel_centre_height: float       # m above ground at rest


@dataclass(frozen=True)
class Derived:
    """Whole-car derived numbers (SI)."""

    total_mass: float
    unsprung_mass: float
    cg_to_front_axle: float          # total-mass CG, m
    cg_to_rear_axle: float
    cg_height: float                 # total-mass CG above ground, m
    total_yaw_inertia: float         # kg m^2, whole car about the total CG
    front_weight_fraction: float
    front: AxleDerived
    rear: AxleDerived
    roll_stiffness_total: float
    roll_stiffness_front_fraction: float
    roll_gradient: float             # rad per m/s^2 of lateral acceleration (suspension only)
    roll_gradient_full: float        # rad per m/s^2: the car's own (tyres, unsprung, gyro)
    roll_gradient_terms: "RollGradientTerms"
    bounce_frequency_hz: float       # half-car, ride rates (springs + tyres in series)
    pitch_frequency_hz: float
    cornering_stiffness_front: float  # N/rad per axle at static load
    cornering_stiffness_rear: float
    pneumatic_trail_front: float     # m, at the static load
    pneumatic_trail_rear: float
    understeer_gradient: float       # rad per m/s^2
    characteristic_speed: float      # m/s (inf for neutral, nan for oversteer)

    def as_dict(self) -> dict:
        """All fields (SI; an undefined figure, nan or inf, as None) and ``units``: the unit
        of every number, by field name. Ready for JSON."""
        def clean(v):
            if isinstance(v, dict):
                return {k: clean(x) for k, x in v.items()}
            return None if isinstance(v, float) and not math.isfinite(v) else v

        return {**clean(asdict(self)), "units": dict(UNITS)}


@dataclass(frozen=True)
class RollGradientTerms:
    """The terms of the full roll gradient (module docstring), SI."""

    sprung_moment_arm: float          # kg m: ms h_s (roll moment per m/s^2 of a_y)
    unsprung_moment_arm: float        # kg m: sum over the wheels of m_u h_w
    wheel_spin_gyroscopic: float      # kg m: sum over the wheels of I_w / R_e
    roll_stiffness_with_tyres: float  # N m/rad: K*_f + K*_r
    gravity_term: float               # N m/rad: g (ms h_s + sum m_u h_w)
    suspension_only: float            # rad per m/s^2
    full: float                       # rad per m/s^2 (nan for a linkage axle)


#: unit of every number of Derived.as_dict(), by field (nested fields by their own name)
UNITS = {
    "total_mass": "kg", "unsprung_mass": "kg", "cg_to_front_axle": "m",
    "cg_to_rear_axle": "m", "cg_height": "m", "total_yaw_inertia": "kg m^2",
    "front_weight_fraction": "1", "roll_stiffness_total": "N m/rad",
    "roll_stiffness_front_fraction": "1", "roll_gradient": "rad/(m/s^2)",
    "roll_gradient_full": "rad/(m/s^2)", "bounce_frequency_hz": "Hz",
    "pitch_frequency_hz": "Hz", "cornering_stiffness_front": "N/rad",
    "cornering_stiffness_rear": "N/rad", "pneumatic_trail_front": "m",
    "pneumatic_trail_rear": "m", "understeer_gradient": "rad/(m/s^2)",
    "characteristic_speed": "m/s",
    # per axle (front, rear)
    "static_axle_load": "N", "static_corner_load": "N", "sprung_corner_load": "N",
    "sprung_corner_mass": "kg", "ride_rate": "N/m", "ride_frequency_hz": "Hz",
    "wheel_hop_frequency_hz": "Hz", "damping_ratio": "1", "roll_stiffness_springs": "N m/rad",
    "roll_stiffness_bar": "N m/rad", "roll_stiffness": "N m/rad",
    "roll_stiffness_with_tyres": "N m/rad", "static_tyre_deflection": "m",
    "wheel_centre_height": "m",
    # roll_gradient_terms
    "sprung_moment_arm": "kg m", "unsprung_moment_arm": "kg m",
    "wheel_spin_gyroscopic": "kg m", "gravity_term": "N m/rad", "suspension_only": "rad/(m/s^2)",
    "full": "rad/(m/s^2)",
}


def roll_gradients(params: VehicleParams, front: AxleDerived, rear: AxleDerived,
                   tyre_radius: float) -> RollGradientTerms:
    """Suspension-only and full steady-state roll gradients [rad per m/s^2] and the terms of
    the full one (module docstring):

        suspension only = ms h_s / (K_phi,f + K_phi,r - ms g h_s)
        full = (ms h_s + sum m_u h_w + sum I_w / R_e) / (K*_f + K*_r - g (ms h_s + sum m_u h_w))

    ``front``, ``rear`` the axles' derived numbers (roll stiffnesses, wheel-centre heights,
    static tyre deflections), ``tyre_radius`` R0 [m]."""
    g = GRAVITY
    ms, h = params.sprung_mass, params.cg_height
    k_susp = front.roll_stiffness + rear.roll_stiffness
    k_series = front.roll_stiffness_with_tyres + rear.roll_stiffness_with_tyres
    unsprung = gyro = 0.0
    for ax, ad in zip(params.axles, (front, rear)):
        unsprung += 2 * ax.unsprung_mass * ad.wheel_centre_height
        gyro += 2 * ax.wheel_spin_inertia / effective_rolling_radius(
            tyre_radius, ad.static_tyre_deflection)
    gravity = g * (ms * h + unsprung)
    linkage = any(ax.type in LINKAGE_TYPES for ax in params.axles)
    full = math.nan if linkage else (ms * h + unsprung + gyro) / (k_series - gravity)
    return RollGradientTerms(
        sprung_moment_arm=ms * h, unsprung_moment_arm=unsprung, wheel_spin_gyroscopic=gyro,
        roll_stiffness_with_tyres=k_series, gravity_term=gravity,
        suspension_only=ms * h / (k_susp - ms * g * h), full=full)


def drive_split(params: VehicleParams) -> tuple[float, float]:
    """Share of the drive torque on the (front, rear) axle from ``driveline.layout``."""
    return formulas.drive_split(params["driveline.layout"],
                                params["driveline.front_torque_fraction"])


def quarter_car_frequencies(ks: float, kt: float, ms: float, mu: float) -> tuple[float, float]:
    """Exact undamped body and wheel-hop frequencies [Hz] of a two-mass quarter car."""
    a = ms * mu
    b = -(ks * mu + (ks + kt) * ms)
    c = ks * kt
    disc = math.sqrt(b * b - 4 * a * c)
    w2_lo = (-b - disc) / (2 * a)
    w2_hi = (-b + disc) / (2 * a)
    return math.sqrt(w2_lo) / (2 * math.pi), math.sqrt(w2_hi) / (2 * math.pi)


def half_car_frequencies(kf: float, kr: float, m: float, iy: float, a: float, b: float
                         ) -> tuple[float, float]:
    """Bounce and pitch frequencies [Hz] of a rigid body on two axle springs.

    ``kf, kr`` axle rates [N/m] (two corners each), ``a, b`` CG to front / rear axle.
    Returns the lower and the higher frequency; for a car these are bounce and pitch
    (the modes are coupled; the names follow the dominant motion).
    """
    ky2 = iy / m
    A = (kf + kr) / m
    B = (kr * b - kf * a) / m
    C = (kf * a * a + kr * b * b) / (m * ky2)
    root = math.sqrt((A - C) ** 2 / 4 + B * B / ky2)
    w2 = ((A + C) / 2 - root, (A + C) / 2 + root)
    return tuple(math.sqrt(w) / (2 * math.pi) for w in w2)


def _once_per_parameter_set(fn):
    """Memoise ``fn(params, tyre)`` by the identities of its (immutable) arguments: the
    derived figures of a parameter set are computed once, however many wheels, cars,
    builds and resets ask. The memo keeps the arguments alive, so an identity is never
    reused while its entry lives; it is emptied when it reaches 512 entries."""
    memo: dict = {}

    def wrapper(params, tyre=None):
        key = (id(params), id(tyre))
        hit = memo.get(key)
        if hit is None:
            if len(memo) >= 512:
                memo.clear()
            hit = memo[key] = (params, tyre, fn(params, tyre))
        return hit[2]

    wrapper.__doc__, wrapper.__name__, wrapper.__wrapped__ = fn.__doc__, fn.__name__, fn
    return wrapper


@_once_per_parameter_set
def derive(params: VehicleParams, tyre=None) -> Derived:
    """All derived quantities of a car. ``tyre`` defaults to the car's own tyre model."""
    tyre = make_tyre(params) if tyre is None else tyre
    g = GRAVITY
    ms = params.sprung_mass
    L = params.wheelbase
    a_s, b_s = params.a, params.b
    fr, rr = params.front, params.rear
    mu_total = 2 * (fr.unsprung_mass + rr.unsprung_mass)
    m = ms + mu_total
    kt = tyre.vertical_stiffness
    r0 = tyre.unloaded_radius

    # static loads: sprung share by moment balance, unsprung at the axles
    sprung_axle = {"front": ms * g * b_s / L, "rear": ms * g * a_s / L}
    axles = {}
    wheel_z = {}
    for name, ax in (("front", fr), ("rear", rr)):
        corner_sprung = sprung_axle[name] / 2
        corner_total = corner_sprung + ax.unsprung_mass * g
        defl = corner_total / kt
        wheel_z[name] = r0 - defl
        m_corner = corner_sprung / g
        f_body, f_hop = quarter_car_frequencies(ax.spring_rate, kt, m_corner, ax.unsprung_mass)
        k_springs = ax.spring_rate * ax.track ** 2 / 2
        k_bar = ax.anti_roll_bar_rate * ax.track ** 2
        k_susp = k_springs + k_bar
        k_tyre = kt * ax.track ** 2 / 2
        axles[name] = AxleDerived(
            static_axle_load=2 * corner_total,
            static_corner_load=corner_total,
            sprung_corner_load=corner_sprung,
            sprung_corner_mass=m_corner,
            ride_rate=ax.spring_rate * kt / (ax.spring_rate + kt),
            ride_frequency_hz=f_body,
            wheel_hop_frequency_hz=f_hop,
            damping_ratio=ax.damping / (2 * math.sqrt(ax.spring_rate * m_corner)),
            roll_stiffness_springs=k_springs,
            roll_stiffness_bar=k_bar,
            roll_stiffness=k_susp,
            roll_stiffness_with_tyres=k_susp * k_tyre / (k_susp + k_tyre),
            static_tyre_deflection=defl,
            wheel_centre_height=wheel_z[name],
        )
    f, r = axles["front"], axles["rear"]
    # total CG (unsprung masses at the axles, at wheel-centre height)
    x_from_front = (ms * a_s + 2 * rr.unsprung_mass * L) / m
    h_total = (ms * params.cg_height + 2 * fr.unsprung_mass * wheel_z["front"]
               + 2 * rr.unsprung_mass * wheel_z["rear"]) / m
    # whole-car yaw inertia about the total CG (parallel axes; corner masses at the wheels)
    iz = params["mass.yaw_inertia"] + ms * (a_s - x_from_front) ** 2
    for ax, x in ((fr, x_from_front), (rr, x_from_front - L)):
        iz += 2 * ax.unsprung_mass * (x * x + (ax.track / 2) ** 2)
        iz += 2 * (WHEEL_TRANSVERSE_INERTIA * ax.wheel_spin_inertia + UPRIGHT_INERTIA)
    k_roll = f.roll_stiffness + r.roll_stiffness
    rg = roll_gradients(params, f, r, r0)  # roll axis on the ground (module docstring)
    f_bounce, f_pitch = half_car_frequencies(2 * f.ride_rate, 2 * r.ride_rate, ms,
                                             params["mass.pitch_inertia"], a_s, b_s)
    cf = 2 * tyre.cornering_stiffness(f.static_corner_load)
    cr = 2 * tyre.cornering_stiffness(r.static_corner_load)
    a_t, b_t = x_from_front, L - x_from_front
    tf = tyre.pneumatic_trail(f.static_corner_load)
    tr = tyre.pneumatic_trail(r.static_corner_load)
    l_eff = a_t - tf + b_t + tr
    k_us = (m / l_eff) * ((b_t + tr) / cf - (a_t - tf) / cr)
    v_char = math.sqrt(L / k_us) if k_us > 0 else (math.inf if k_us == 0 else math.nan)
    return Derived(
        total_mass=m,
        unsprung_mass=mu_total,
        cg_to_front_axle=a_t,
        cg_to_rear_axle=b_t,
        cg_height=h_total,
        total_yaw_inertia=iz,
        front_weight_fraction=f.static_axle_load / (f.static_axle_load + r.static_axle_load),
        front=f,
        rear=r,
        roll_stiffness_total=k_roll,
        roll_stiffness_front_fraction=f.roll_stiffness / k_roll,
        roll_gradient=rg.suspension_only,
        roll_gradient_full=rg.full,
        roll_gradient_terms=rg,
        bounce_frequency_hz=f_bounce,
        pitch_frequency_hz=f_pitch,
        cornering_stiffness_front=cf,
        cornering_stiffness_rear=cr,
        pneumatic_trail_front=tf,
        pneumatic_trail_rear=tr,
        understeer_gradient=k_us,
        characteristic_speed=v_char,
    )


def summary_lines(params: VehicleParams, d: Derived) -> list[str]:
    """Human-readable lines for `vehicle info` (degrees and g only here, at the edge)."""
    deg_per_g = d.roll_gradient * GRAVITY * 180 / math.pi
    us_deg_per_g = d.understeer_gradient * GRAVITY * 180 / math.pi
    lines = [
        f"{params.name}: {params['meta.description']}",
        f"  total mass {d.total_mass:.1f} kg (unsprung {d.unsprung_mass:.1f} kg), "
        f"front weight {100 * d.front_weight_fraction:.1f} %",
        f"  total CG {d.cg_to_front_axle:.3f} m behind front axle, {d.cg_height:.3f} m high; "
        f"yaw inertia {d.total_yaw_inertia:.1f} kg m^2",
    ]
    for name, ax in (("front", d.front), ("rear", d.rear)):
        lines.append(
            f"  {name}: corner load {ax.static_corner_load:.0f} N, ride {ax.ride_frequency_hz:.2f}"
            f" Hz, hop {ax.wheel_hop_frequency_hz:.1f} Hz, zeta {ax.damping_ratio:.2f}, roll "
            f"stiffness {ax.roll_stiffness / 1000:.1f} kN m/rad (bar {ax.roll_stiffness_bar / 1000:.1f})")
    full = d.roll_gradient_full * GRAVITY * 180 / math.pi
    full_text = (f"{full:.2f} deg/g full (the car in a steady turn, ISO 4138: tyres in series, "
                 "unsprung masses, wheel spin)") if math.isfinite(full) else (
        "full: n/a (a linkage axle; see its roll centre below)")
    lines += [
        f"  roll stiffness front share {100 * d.roll_stiffness_front_fraction:.1f} %",
        f"  roll gradient {full_text}; {deg_per_g:.2f} deg/g suspension only (sprung mass on "
        "springs and bars, rigid tyres)",
        f"  bounce {d.bounce_frequency_hz:.2f} Hz, pitch {d.pitch_frequency_hz:.2f} Hz",
        f"  axle cornering stiffness front {d.cornering_stiffness_front / 1000:.1f} kN/rad, "
        f"rear {d.cornering_stiffness_rear / 1000:.1f} kN/rad",
        f"  understeer gradient {us_deg_per_g:.2f} deg/g, characteristic speed "
        f"{kmh(d.characteristic_speed):.0f} km/h",
    ]
    return lines

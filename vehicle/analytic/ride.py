"""Linear 7-DOF full-car ride model of the speed-hump study (Azman, King & Rahnejat 2007,
docs/azman_2007_speed_bumps.md): the analytic side of the ride cross-check against the MuJoCo
car, built from the same VehicleParams and tyre.

Frame, signs and units (vehicle.conventions, ISO 8855, SI)
----------------------------------------------------------
Body axes at the *sprung* CG: x forward, y left, z up. Degrees of freedom, all measured from
the static equilibrium (the design position, where the MuJoCo car rests with zero travel):

    x = [z, theta, phi, zw_fl, zw_fr, zw_rl, zw_rr]

``z`` heave of the sprung CG (up), ``theta`` pitch (about +y: nose *down* positive),
``phi`` roll (about +x: right side *down* positive), ``zw_i`` the vertical displacement of
wheel centre i. Corner i sits at x_i = +a (front) / -b (rear) from the sprung CG and
y_i = +-t/2 (left +); the body point above it moves by

    zb_i = z - x_i theta + y_i phi                    (small angles)

and the suspension travel (jounce, positive in bump) is s_i = zw_i - zb_i.

Forces (the MuJoCo car of vehicle.build, linearised about its static state):

* corner spring k_i and damper c_i (wheel rates) on s_i: force -k_i s_i - c_i s_i' on the
  wheel, the reaction on the body at (x_i, y_i);
* anti-roll bar per axle, ``bar_law="relative"`` (default, identical to the MuJoCo tendon on
  q_left - q_right): force -k_bar (s_l - s_r) on the left wheel, +k_bar (s_l - s_r) on the
  right one, reactions on the body. ``bar_law="paper"``: the seed's form, see below;
* tyre: radial spring kt and damper ct between the wheel centre and the road height under
  it (the MuJoCo contact reads the road at the wheel centre): force
  kt (zr_i - zw_i) + ct (zr_i' - zw_i') on the wheel. The tyre never leaves the road here
  (linear model: fz may go negative where MuJoCo's clips at 0).

Equations M x'' + C x' + K x = Bk zr + Bc zr' + Bb rb with

    M = diag(m_s, I_yy, I_xx, mu_f, mu_f, mu_r, mu_r)
    K = S^T diag(k) S + sum_axles k_bar (S_l - S_r)^T (S_l - S_r) + diag(0, 0, 0, kt x 4)
    C = S^T diag(c) S + diag(0, 0, 0, ct x 4)

``S`` (4 x 7) maps x to the travels, row i = [-1, x_i, -y_i, e_i]. ``I_xx, I_yy`` are the
sprung roll and pitch inertias about the sprung CG. The product of inertia I_xz is ignored
(it couples roll with yaw, which this model does not have; the sedan's is 0).

State-space form: X = [x, x'], X' = A X + B u, u = [zr (4), zr' (4), rb (2)],

    A = [[0, I], [-M^-1 K, -M^-1 C]],   B = [[0], [M^-1 [Bk, Bc, Bb]]].

Options: what the plain 7-DOF model leaves out of the MuJoCo car
-----------------------------------------------------------------
The defaults give the textbook model above. The options add, each linearised, what the
MuJoCo car has besides (test_ride_crosscheck and test_ride_frf measure their sizes):

* ``gravity``: the pendulum stiffness of the tilted body, K_theta -= sum F_s (h - z_wc),
  K_phi -= sum (F_s h + m_u g z_wc) (:meth:`RideModel.gravity_stiffness`; h CG height,
  z_wc wheel-centre height, F_s sprung corner load). In roll the lever is the full CG
  height because the wheels tilt with the body and the contact point moves to the bottom
  of the tilted wheel (vehicle.contact), i.e. to ground level. -10 % of the roll stiffness
  of the sedan, -2 % of the pitch stiffness.
* ``unsprung_inertia``: the unsprung bodies turn with the body in roll and pitch (their
  slides are fixed to it) and sit z_c = z_wc - h below the sprung CG: their lever as a
  reduced mass (the car free to translate) plus their own inertias
  (:meth:`RideModel.unsprung_inertia_terms`): +6 % of I_xx, +0.6 % of I_yy.
* ``lateral``: an eighth DOF, the sway y of the car (unsprung masses at y - z_c phi), and per
  wheel the lateral tyre deflection state of vehicle.contact's transient slip,
      u' = v_P - (|V| / sigma) u,   Fy = -(C_alpha / sigma) u - c_y u' - c_low(V) v_P,
  with v_P = y' + h phi' the lateral velocity of the contact point (at ground level, h
  below the CG), C_alpha and sigma the tyre's cornering stiffness and relaxation length
  at the static load, c_low vehicle.contact's low-speed slip damping; Fy acts at ground
  level (generalised forces Fy on y, h Fy on phi). Without it the body rolls about its
  own CG; with it, at speed or at rest, the tyres hold the contact points and roll
  couples with sway: at 20 km/h this is what the roll over a split hump needs (the
  plain model misses the MuJoCo roll rate by ~20 %). Yaw, longitudinal motion and tyre
  longitudinal forces remain out (options ``yaw`` and ``longitudinal``).
* ``yaw`` (with ``lateral``): a ninth DOF, the yaw psi of the car about the sprung CG
  (unsprung masses at their x_i, y_i: M_psi = I_zz + sum m_u (x_i^2 + y_i^2), couplings
  sum m_u x_i with sway and -sum m_u x_i z_c with roll); the contact points' lateral
  velocity becomes v_P = y' + x_i psi' + h phi' - V psi (the wheel heading turns with the
  car), the lateral forces yaw the car by x_i Fy, and with ``longitudinal`` the
  longitudinal ones by -y_i Fx (and -y_i of the tilted normal's horizontal part). Over an
  anti-phase or one-track road the front and rear lateral forces differ (the rear ones
  later by L / V): the sway DOF alone cannot follow them. Steering is held unless
  ``driver_preview`` = D [m] adds the driver of the MuJoCo runs, vehicle.drivers'
  pure-pursuit PathFollower on a straight line, linearised: front road-wheel angle
  delta = 2 (L + K V^2) / D * (-(y - b psi) / D - psi - (v_y - V psi - b psi') / V)
  (K the understeer gradient, v_y the car's lateral velocity at its CG), which turns the
  front wheels' slip velocity by -V delta.
* ``crossfall`` (with ``lateral``): the normal force tilts with the road's lateral slope,
  taken under each axle as (zr_l - zr_r) / t (exact on vehicle.roughness' two-track
  roads, whose cross-section is straight): a lateral force -F_z0 g_y at the contact
  point, on sway, on roll (lever h: ground level) and on yaw (x_i). The lateral
  counterpart of ``longitudinal``'s tilted normal; over an anti-phase road it is the
  largest lateral input (a split hump's wheels sit on its flat parts: there it
  overstates the slope). Why ground level and not the wheel centre: vehicle.contact puts
  the contact point P in the wheel plane, below the centre along the road normal's
  projection on that plane, and applies F_z n at P. Along x the wheel plane contains n,
  so the tilted normal passes through the centre (``longitudinal``); across it does not:
  n = (0, -g_y, 1) leans out of the plane of a wheel that stays upright with the body, P
  stays below the centre, and the line of action of F_z n passes R g_y beside it. Its
  roll moment about the sprung CG is -h F_z0 g_y, h the full CG height; the tyres' lateral
  forces that balance it act at the same points, so on a steady crossfall the two cancel
  in roll. (Until this was found the option put it through the centre, lever h - z_wc:
  over the anti-phase road at 60 km/h that overstated roll by 5 % and the rear tyre load
  and travel by 14-20 % at 1.2-1.8 Hz, about half of the model's whole deficit there.)

* ``gyroscopic`` (with ``yaw``): the wheels' spin angular momentum H = sum I_w V / r_e
  (r_e = R0 - delta0 / 3, the kernel's rolling radius; 335 N m s on the sedan at 60
  km/h) turns with the body: a roll rate needs the yaw moment H phi' from the body and
  a yaw rate the roll moment -H psi' (the derivative of H y_body under the body's
  rotation), so the car feels +H psi' in roll and -H phi' in yaw (a skew-symmetric
  velocity coupling, :meth:`RideModel.velocity_matrix`; a left turn's yaw rate rolls
  the car out of the turn, as in vehicle.derived's roll gradient). Over the anti-phase
  road at 60 km/h it is 25 % of the yaw response at 1.2 Hz and 8 % of the rear tyre
  load; MuJoCo's rigid bodies have it exactly (a run with the spin inertias cut from 1.7
  to 0.2 kg m^2 changed MuJoCo's yaw FRF by +25 % and this term's prediction by +26 %).
  Left out: the front wheels' steer rate times their momentum (< 1 % of the roll
  moments here).

* ``aligning`` (with ``yaw``): the tyres' aligning moments Mz = -t Fy (t the pneumatic
  trail, :attr:`pneumatic_trail`, from the tyre at the static load; the kernel applies
  Mz about the road normal at P): each lateral force acts t behind its contact point in
  yaw (:attr:`G_force` against :attr:`G`, where the slip velocity is taken). The front
  ones reach the body through the steer servo (vehicle.build), stiff enough that the
  steer deflection they cause is < 1 % of the steer (0.1 mrad under 60 N m). A linear tyre with
  t = 0.068 m against t = 0: MuJoCo's rear tyre load FRF changes by +13 % at 1.5 Hz,
  this option by +14 %.

* ``steering_lag`` and ``driver_sample`` [s] (with ``driver_preview``, section
  "Steering"): the MuJoCo driver's command is computed once per output sample (its
  velocity feedback one sample old) and the steer hinge follows it through the steer
  servo (an overdamped second-order lag, kv / kp = 9 ms at low frequency). Together
  about 13 ms: at 1-2 Hz, 5-10 deg of the steer phase, which the roll,
  sway and yaw of the path-following car feel.

* ``slip_rms`` (with ``lateral``; section "Tyre at a slip level"): the lateral tyre's
  cornering stiffness and trail at a given r.m.s. slip instead of at zero slip.

* ``camber`` (with ``lateral``): the wheels tilt with the body (their slides are fixed to
  it) and the road normal with the crossfall, so each wheel runs at the camber
  gamma_i = phi - (zr_l - zr_r) / t of vehicle.contact's asin(a . n); the tyre's camber
  thrust dFy/dgamma and moment dMz/dgamma at the static load and zero slip
  (:func:`camber_gains`) act at the contact point (sway, roll lever h, yaw x_i; the
  moment in yaw), at once (the kernel passes camber to the tyre without relaxation). The
  Fiala and linear tyres have none; the sedan's Magic Formula tyre has -2340 N/rad at
  2.9 kN, 4 % of its cornering stiffness but 10-50 % of its lateral force over the
  anti-phase road at 0.5-4 Hz: without it that car's rear tyre load misses MuJoCo's by
  21 % and 18 deg at 2.2 Hz, with it by 4.4 % and 3.2 deg.

* ``integrator_step`` = h [s]: what MuJoCo's implicitfast integration at the timestep h
  adds to the car's vertical dynamics. Velocities live between steps (v_k+1 = v_k + h a_k,
  q_k+1 = q_k + h v_k+1, a central difference in q); the joint dampers of the suspension
  are implicit, c v_k+1, i.e. they act on the velocity half a step after the instant of
  the forces they join, c v(t + h/2) = c v + (c h / 2) a: an inertia c h / 2 on each
  suspension travel (0.89 kg front, 0.82 kg rear on the sedan at 1 ms, 2.7 % of its
  unsprung mass); the kernel's tyre damper ct acts on v_k, half a step before, -ct h / 2
  on each tyre deflection. Above the wheel hop this is MuJoCo's whole difference from the
  continuous model over the FRF study's roads at 1 ms: heave, seat acceleration and travel
  2-4 % below it at 14-20 Hz without the term, within 0.3 % with it. The anti-roll-bar
  tendon and the springs carry no damping; the steer servo's damping is implicit too but
  its lag at 0.5-5 Hz is the continuous one within 0.1 deg (test_ride_frf).

* ``longitudinal``: the car's forward motion X, the four wheel spins phi_i and, per wheel,
  the longitudinal tyre deflection of vehicle.contact's transient slip, with the driver's
  PI speed control (``speed_gains`` = (kp, ki) of vehicle.drivers.SpeedPI), linearised
  about steady cruise at ``speed`` (section "Longitudinal" below). Over a rough road the
  tyres' normal forces tilt with the road, and the slip forces respond: what pitches the
  MuJoCo car besides the vertical inputs.

Longitudinal (option ``longitudinal``)
--------------------------------------
Coordinates added: X (forward displacement of the sprung CG) and phi_i (spin angles);
first-order states: u_x,i (longitudinal carcass deflections) and the speed error's
integral. Kinetic energy adds (m_s + sum m_u) X'^2 / 2 + sum m_u (X' + z_c theta') X' (the
wheel centres z_c = z_wc - h below the CG move by z_c theta in pitch) and
sum I_w (phi_i' + theta')^2 / 2 (a wheel turns with the body in pitch plus its spin).
Per wheel, from vehicle.contact (linearised; V the speed, r_e = R0 - delta0 / 3,
Omega0 = V / r_e):

    V_sx = X' - h theta' - r_e (phi' + theta') + Omega0 (zr - zw) / 3  [- y_i psi']
           (contact-point speed at ground level, h below the CG; the spin; the rolling
            radius R0 - delta / 3 changing with the tyre deflection; with ``yaw`` the
            contact point's forward speed in yaw, so that the longitudinal forces' yaw
            moment -y_i Fx has its kinematic counterpart)
    u_x' = -V_sx - (V / sigma) u_x,     Fx = C_kappa u_x / sigma + c_x u_x'
    on a road of slope s = zr' / V the normal force F_z0 n has the horizontal part -F_z0 s

and the generalised forces: horizontal -F_z0 s + Fx on X; on theta -h Fx (at the contact
point) + (h - z_wc) F_z0 s (the tilted normal passes through the wheel centre); on phi_i
-z_wc Fx; the rolling-resistance moment dMy/dFz dFz on theta and phi_i; the drive torque
(drive split / 2) m r0 (kp e + ki int e) on the driven spins, e = minus the whole car's
forward speed change. Vertical forces are unchanged to first order. At low frequency the
tilted normal's pitch moment cancels the ``gravity`` term's (a coasting car on a grade
has no load transfer); the driver's drive force does not, and at the wheelbase-filter
pitch notches (f = k V / L) this is most of the pitch. Needs speed > 0.

Steering (options ``steering_lag``, ``driver_sample``)
-----------------------------------------------------
The linearised driver's law delta_cmd = dq . q + dv . q' (``driver_preview``) is what
vehicle.drivers.PathFollower computes at each output sample t_k for t_k+1 with the
positions extrapolated there, i.e. its velocity terms are one sample T old: with
``driver_sample`` = T, dv . q' is delayed by the first-order Pade approximant
(1 - sT/2)/(1 + sT/2) (one state w, w' = (2/T)(dv . q' - w), delayed = 2w - dv . q').
The follower's course is its predicted heading plus the slip angle of its observed
velocity, vy / V, whose -V psi part is one sample old too: psi(t + T) - psi(t) is left,
-g T psi' at t - T/2 in the command, half of it in the delayed terms and half not (6 %
of the yaw-rate term on the sedan at 60 km/h; without it the driver-vehicle sway mode at
0.6 Hz is too lightly damped and the van's rear travel misses MuJoCo's by 7.4 %).
The kernel ramps the command linearly between samples (no further delay) into the steer
servo of vehicle.build, force kp (delta_cmd - delta) - kv delta' on the steered corner of
inertia J about its hinge (:func:`steered_inertia`): :func:`steering_servo_dynamics` gives
omega^2 = kp / J, 2 zeta omega = kv / J (omega = 787 rad/s, zeta = 3.6 for the sedan: real
poles at kp / kv = 111 rad/s and kv / J). With ``steering_lag`` the two states delta,
delta' follow delta'' = omega^2 (delta_cmd - delta) - 2 zeta omega delta' + (Mz - H_w phi') / J, and the
front wheels' slip velocity takes -V delta (the actual angle) instead of -V delta_cmd. The
last term is what the steered corners feel besides the servo: with ``aligning`` the front
tyres' aligning moments Mz = -t Fy (their mean), with ``gyroscopic`` the moment H_w phi'
about the steer axis that a wheel of spin momentum H_w = I_w V / r_e needs to turn with
the body's roll rate (d/dt H = w x H). Each is a yield of the order of 0.5 % of the steer
at 0.5-3 Hz on the FRF study's anti-phase road; with both, MuJoCo's steer over its
command matches the model's within 0.15 % and 0.02 deg there (0.7-1.0 % without them).
These states sit at the end of the state vector (``steer_states``).

Tyre at a slip level (option ``slip_rms``)
-----------------------------------------
The linear model uses the tyre's slopes at zero slip; a Fiala or Magic Formula tyre
softens with slip (Fiala: Fy = -C s (1 - x + x^2 / 3), Mz = (w / 3) C s (1 - x)^3,
x = C |s| / (3 mu F_z), s = tan(alpha)), so over a rough road its effective gains depend
on how far the slips range. With ``slip_rms`` = sigma_i per wheel the lateral gains are
the Gaussian statistical linearisation of the tyre's own curves at the static load
(:func:`equivalent_lateral_gains`: C_eq = -E[s Fy(s)] / E[s^2], the gain with the least
mean-square error for a zero-mean Gaussian s of r.m.s. sigma; likewise the aligning
stiffness, trail = its ratio to C_eq); the carcass damping, which the kernel turns into
slip through the zero-slip stiffness, scales by C_eq / C. :meth:`RideModel.
linearised_for_road` finds the sigma_i a road gives (the closed-form r.m.s. of Fy over it,
divided by C_eq, to a fixed point). On the FRF study's anti-phase road (Gd(n0) = 256e-6
m^3, 60 km/h) the slips reach sigma = 0.0035: C_eq = 0.969 C and t_eq = 0.94 t, small
changes that matter where the lateral tyre dominates (1.2-2 Hz: roll, sway and yaw).
Between that road and one of a quarter of its amplitude (sigma = 0.0009) MuJoCo's rear
tyre load FRF changes by +2.6 % at 1 Hz to +8.8 % at 2 Hz and its yaw by up to +5 %; the
model linearised for each road by +2.7 % to +9.8 % and up to +4.8 % (roll within 0.3 %):
the amplitude dependence is the tyre's. The model's r.m.s. lateral forces over the
study's road (170 N front, 159 N rear) are MuJoCo's within 0.5 %.

Frequency responses
-------------------
:func:`wheel_frequency_response` gives H(jw) = C (jw I - A)^-1 B_w + D per unit road height
under each wheel (B_w: the input matrix of zr, its rate jw zr and, for the paper bar law,
rb = zr_l - zr_r linearised); outputs ``heave``, ``pitch``, ``roll``, their
``_acceleration``, ``seat_acceleration`` (vertical at a vehicle.comfort.SeatPoint,
z - x_s theta + y_s phi differentiated twice), and per corner ``travel_c``, ``fz_c``
(dynamic tyre load kt (zr - zw) + ct (zr' - zw')), ``zw_c``; with the lateral options
also ``sway`` (y), ``yaw`` (psi), ``steer`` (the front road-wheel angle: the driver's, or
the steer servo's with ``steering_lag``), ``steer_command`` (the command the servo
receives) and per corner ``fy_c`` (lateral tyre force, ISO-W: the kernel's sign; with
``camber`` its camber thrust included). A road of two tracks
(vehicle.roughness) reaches wheel i as w_L(y_i) z_L + w_R(y_i) z_R delayed by
(a - x_i) / V (:func:`track_frequency_response`); a one-input road (in-phase, anti-phase,
or one track) per unit height under a reference wheel (:func:`road_frequency_response`).
:func:`response_psd` is H S H^H with S the tracks' spectral matrix in time,
S_n(f / V) / V, and :func:`rms_over_road` its integral (optionally weighted by ISO 2631
Wk or Wd): the closed-form RMS over a random road.

The anti-roll bar and the seed's road-profile roll correction
-------------------------------------------------------------
The seed writes the bar's roll moment on the body as K_roll (phi + dphi) with
dphi = arctan(Z_rp / track), Z_rp the height difference of the left and right contact
patches. In ISO signs, with Z_rp = h_right - h_left (heights up), the restoring moment on
the body about +x is

    Mx_paper = -K_roll (phi + arctan(Z_rp / t)),      K_roll = k_bar t^2      (1)

i.e. the bar winds up by the body roll *relative to the road plane*: a left-side hump
(h_left > h_right) tilts the road plane to positive roll arctan((h_l - h_r)/t), and a body
that follows it exactly loads the bar with nothing.

The relative-travel law (the MuJoCo tendon) gives, with s_l - s_r = (zw_l - zw_r) - t phi
(exactly linear in the travels; t phi stands for t sin phi of the slide geometry),

    F_left = -k_bar (s_l - s_r),  F_right = +k_bar (s_l - s_r)   (on the wheels)
    Mx_rel = (+t/2)(-F_left) + (-t/2)(-F_right) = t k_bar (s_l - s_r)   (reactions, body)
           = -K_roll (phi - (zw_l - zw_r) / t)                                   (2)

So (2) is (1) with the arctan linearised and Z_rp taken as the *wheel-centre* height
difference zw_r - zw_l. Since zw = zr - (tyre deflection change), the two agree exactly when
the left and right tyre deflections change alike, i.e. for rigid tyres or for the seed's
model, which has no wheel-hop DOF (its limitation (c)): then the wheel follows the road and
the wheel-centre difference *is* the contact-patch difference. With compliant tyres the
paper's form (1) overstates the bar wind-up on a split hump by the tyre-deflection
difference: K_roll (dl_l - dl_r) / t, dl the tyre compression change; the bar's own force
compresses the tyre under the hump further and lifts the other one, which (1) ignores. The
linearisation error of arctan is (Z/t)^3 / 3: 1e-4 relative at a 75 mm hump on a 1.39 m
track. ``bar_law="paper"`` implements (1) in the 7-DOF model: the bar's road term is the
extra input rb = t arctan(Z_rp,road / t) per axle (exact arctan: it depends on the road
only), and the wheel-height difference drops out of the bar, so K loses its symmetry;
the bar's reaction still goes to the two wheels, so force and moment balance hold.
Its bar acts body-to-road, in parallel with the tyres instead of in series: on the sedan
the roll mode rises from 2.74 to 2.91 Hz and the tramp modes lose the bar; over the split
hump at 20 km/h roll differs from the relative law's by ~2 % NRMSE, roll rate by ~3.5 %,
and against MuJoCo the relative law is the closer (test_ride_model checks that the two
converge as the tyres become rigid).

Modes
-----
:meth:`RideModel.modes` solves K v = w^2 M v (undamped) and the eigenproblem of A (damped).
Labels by dominant kinetic energy, in the coordinates z, theta, phi and per axle the
in-phase ``hop_front``/``hop_rear`` (zw_l + zw_r) and anti-phase ``tramp_front``/
``tramp_rear`` (zw_l - zw_r) wheel motions (and ``sway`` with ``lateral``). Damped modes
come from the complex eigenvalues of A(speed): frequency |lambda| / 2 pi, damped frequency
Im(lambda) / 2 pi, damping ratio -Re(lambda) / |lambda|; with ``lateral`` they depend on the
speed (the tyre lag sigma / V) and roll splits into two roll-sway modes.

Time response
-------------
:meth:`RideModel.simulate` drives each wheel with road.height(x_i + x_cg(t), y_i) (the
analytic road), x_cg(t) = x0 + V t by default (so the rear wheels follow the front ones
L / V later) or a given path, road rates by central difference along x, and integrates the
state equation exactly for inputs linear between samples (first-order hold, matrix
exponential). The output channels are those of vehicle.results, in the project's signs:
time, x, heave, pitch, roll, pitch_rate, roll_rate, travel_c, fz_c (static load plus the
tyre's spring and damper forces), deflection_c (static plus change), and with ``lateral``
y (sway), fy_c, steer and steer_command (with ``driver_preview``); also zw_c, zr_c (wheel and road heights). roll_rate and pitch_rate are
phi' and theta' (equal to the body-axis rates to first order).
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from vehicle.conventions import CORNER_AXLE, CORNER_SIDE, CORNERS, GRAVITY
from vehicle.derived import Derived, derive
from vehicle.params import VehicleParams, load_preset
from vehicle.results import Result
from vehicle.road import Road
from vehicle.formulas import effective_rolling_radius

DOFS: tuple[str, ...] = ("heave", "pitch", "roll") + tuple(f"zw_{c}" for c in CORNERS)
MODE_LABELS: tuple[str, ...] = ("heave", "pitch", "roll", "hop_front", "tramp_front",
                                "hop_rear", "tramp_rear")
BAR_LAWS = ("relative", "paper")
#: r.m.s. slip below which the zero-slip gains stand (a tyre curve is linear there to far
#: better than the quadrature resolves)
SLIP_RMS_LINEAR = 1e-6
INPUTS: tuple[str, ...] = (tuple(f"zr_{c}" for c in CORNERS)
                           + tuple(f"zr_rate_{c}" for c in CORNERS) + ("rb_front", "rb_rear"))


# ------------------------------------------------------------------------------------------
# The bar laws as plain functions (signs: module docstring)
# ------------------------------------------------------------------------------------------
def bar_wheel_forces(k_bar: float, s_left, s_right):
    """Relative-travel law (the MuJoCo tendon): vertical forces on the (left, right) wheels."""
    rel = np.asarray(s_left) - np.asarray(s_right)
    return -k_bar * rel, k_bar * rel


def bar_roll_moment_relative(k_bar: float, track: float, s_left, s_right):
    """Roll moment [N m] about +x on the body from the relative-travel law, eq. (2)."""
    return track * k_bar * (np.asarray(s_left) - np.asarray(s_right))


def bar_roll_moment_paper(k_roll: float, phi, z_rp, track: float):
    """The seed's form, eq. (1): moment about +x on the body, -K_roll (phi + dphi),
    dphi = arctan(Z_rp / track), ``z_rp`` = right minus left contact-patch height [m]."""
    return -k_roll * (np.asarray(phi) + np.arctan(np.asarray(z_rp) / track))


def road_roll_angle(h_left, h_right, track: float):
    """Roll angle of the road plane under an axle (ISO: left side up positive)."""
    return np.arctan((np.asarray(h_left) - np.asarray(h_right)) / track)


# ------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Mode:
    """One mode. ``shape`` over DOFS (mass-normalised for undamped modes, the displacement
    part of the complex eigenvector for damped ones); ``energy`` the kinetic-energy fraction
    of each label of MODE_LABELS."""

    label: str
    frequency_hz: float          # undamped: natural; damped: |lambda| / 2 pi
    damped_frequency_hz: float   # Im(lambda) / 2 pi (= frequency_hz when undamped)
    damping_ratio: float
    shape: np.ndarray
    energy: dict


class RideModel:
    """The linear full-car ride model of a car (see the module docstring).

    ``bar_law``: "relative" (the MuJoCo tendon) or "paper" (the seed's eq. (1)).
    ``gravity``: add the pendulum stiffness of :meth:`gravity_stiffness`.
    ``unsprung_inertia``: add the unsprung bodies' inertia of :meth:`unsprung_inertia_terms`.
    ``lateral``: add the sway DOF and the tyres' lateral relaxation (module docstring).
    ``longitudinal``: add the forward motion, wheel spins, longitudinal tyre deflections
    and the driver's PI speed control with ``speed_gains`` (module docstring).
    ``yaw`` (with ``lateral``): add the yaw DOF (module docstring).
    The defaults give the plain 7-DOF textbook model.
    """

    def __init__(self, params: VehicleParams, tyre=None, bar_law: str = "relative",
                 gravity: bool = False, unsprung_inertia: bool = False,
                 lateral: bool = False, longitudinal: bool = False,
                 speed_gains: tuple[float, float] | None = None, yaw: bool = False,
                 driver_preview: float | None = None, crossfall: bool = False,
                 gyroscopic: bool = False, aligning: bool = False,
                 steering_lag: bool = False, driver_sample: float = 0.0,
                 slip_rms=None, camber: bool = False, integrator_step: float = 0.0):
        from vehicle.tyres import make_tyre

        if bar_law not in BAR_LAWS:
            raise ValueError(f"bar_law = {bar_law!r}: one of {', '.join(BAR_LAWS)}")
        self.params = params
        self.tyre = make_tyre(params) if tyre is None else tyre
        self.bar_law = bar_law
        self.gravity = gravity
        self.unsprung_inertia = unsprung_inertia
        if not (integrator_step >= 0 and math.isfinite(integrator_step)):
            raise ValueError(f"integrator_step = {integrator_step} [s]: give MuJoCo's timestep "
                             "(>= 0; 0 for the continuous model)")
        self.integrator_step = float(integrator_step)
        self.lateral = lateral
        self.longitudinal = longitudinal
        if yaw and not lateral:
            raise ValueError("the yaw option needs lateral=True (the tyres' lateral forces)")
        self.yaw = yaw
        if driver_preview is not None and not (yaw and driver_preview > 0):
            raise ValueError("driver_preview [m] needs yaw=True and a positive distance")
        self.driver_preview = None if driver_preview is None else float(driver_preview)
        if crossfall and not lateral:
            raise ValueError("the crossfall option needs lateral=True")
        self.crossfall = crossfall
        if gyroscopic and not yaw:
            raise ValueError("the gyroscopic option needs yaw=True (it couples roll and yaw)")
        self.gyroscopic = gyroscopic
        if aligning and not yaw:
            raise ValueError("the aligning option needs yaw=True (the aligning moments yaw "
                             "the car)")
        self.aligning = aligning
        if (steering_lag or driver_sample) and driver_preview is None:
            raise ValueError("steering_lag and driver_sample need driver_preview (the "
                             "linearised driver whose steering they delay)")
        if not (driver_sample >= 0 and math.isfinite(driver_sample)):
            raise ValueError(f"driver_sample = {driver_sample} [s]: give a sample time >= 0")
        self.steering_lag = steering_lag
        self.driver_sample = float(driver_sample)
        if speed_gains is None:
            from vehicle.drivers import SpeedPI

            fields = SpeedPI.__dataclass_fields__
            speed_gains = (fields["kp"].default, fields["ki"].default)
        self.speed_gains = tuple(float(g) for g in speed_gains)
        self.dofs = DOFS + (("sway",) if lateral else ()) + (("yaw",) if yaw else ())
        self.n = len(self.dofs)
        # coordinates: the DOFs, then with ``longitudinal`` the car's x and the wheel spins
        self.nq = self.n + (5 if longitudinal else 0)
        self.derived: Derived = derive(params, self.tyre)
        self.kt = float(self.tyre.vertical_stiffness)
        self.ct = float(self.tyre.vertical_damping)
        axle = [params.axles[CORNER_AXLE[i]] for i in range(4)]
        self.x = np.array([ax.x for ax in axle])
        self.y = np.array([CORNER_SIDE[i] * axle[i].track / 2 for i in range(4)])
        self.track = np.array([ax.track for ax in params.axles])
        self.k = np.array([ax.spring_rate for ax in axle])
        self.c = np.array([ax.damping for ax in axle])
        self.k_bar = np.array([ax.anti_roll_bar_rate for ax in params.axles])
        self.mu = np.array([ax.unsprung_mass for ax in axle])
        ad = [(self.derived.front, self.derived.rear)[CORNER_AXLE[i]] for i in range(4)]
        self.static_load = np.array([a.static_corner_load for a in ad])
        self.static_deflection = np.array([a.static_tyre_deflection for a in ad])
        self.sprung_load = np.array([a.sprung_corner_load for a in ad])
        self.wheel_centre_height = np.array([a.wheel_centre_height for a in ad])
        # lateral tyre: cornering stiffness and relaxation length at the static loads
        self.cornering_stiffness = np.array([
            self.tyre.cornering_stiffness(float(self.static_load[i]), CORNER_SIDE[i])
            for i in range(4)])
        self.relaxation_length = np.array([
            float(np.asarray(self.tyre.relaxation_lengths(float(self.static_load[i]),
                                                          CORNER_SIDE[i])).reshape(-1)[1])
            for i in range(4)])
        # the lateral carcass damping of the MuJoCo car's transient tyre (vehicle.contact)
        from vehicle.contact import carcass_damping
        from vehicle.conventions import GRAVITY

        zeta = self.params["tyre.carcass_damping_ratio"] if self.params["tyre.transient"] else 0.0
        self.carcass_damping = np.array([
            carcass_damping(self.cornering_stiffness[i], self.relaxation_length[i],
                            self.static_load[i] / GRAVITY, zeta) for i in range(4)])
        # the aligning moment's lever behind the contact point (vehicle.tyres), at the
        # static load
        self.pneumatic_trail = np.array([
            float(self.tyre.pneumatic_trail(float(self.static_load[i]), CORNER_SIDE[i]))
            for i in range(4)])
        if camber and not lateral:
            raise ValueError("the camber option needs lateral=True")
        self.camber = camber
        # camber thrust and moment per radian of the kernel's camber asin(a . n) (a the
        # upright's y axis, n the road normal) at the static load and zero slip
        self.camber_stiffness, self.camber_moment = np.zeros(4), np.zeros(4)
        if camber:
            for i in range(4):
                self.camber_stiffness[i], self.camber_moment[i] = camber_gains(
                    self.tyre, float(self.static_load[i]), CORNER_SIDE[i])
        self.slip_rms = None
        if slip_rms is not None:
            self._linearise_lateral(slip_rms)
        self._build()

    def _linearise_lateral(self, slip_rms) -> None:
        """Replace the lateral tyre's zero-slip gains by their Gaussian statistical
        linearisation at the r.m.s. slip ``slip_rms`` (module docstring, "Tyre at a slip
        level")."""
        sig = np.broadcast_to(np.asarray(slip_rms, dtype=float), (4,)).copy()
        if not (np.all(np.isfinite(sig)) and np.all(sig >= 0) and np.all(sig < 0.5)):
            raise ValueError(f"slip_rms = {slip_rms}: give the r.m.s. of tan(slip angle) "
                             "per wheel, 0 <= value < 0.5")
        for i in range(4):
            if sig[i] < SLIP_RMS_LINEAR:
                continue
            c_eq, trail = equivalent_lateral_gains(self.tyre, float(self.static_load[i]),
                                                   float(sig[i]), CORNER_SIDE[i])
            # the kernel turns the carcass damping into slip through the zero-slip
            # stiffness, so the damping passes the same equivalent gain
            self.carcass_damping[i] *= c_eq / self.cornering_stiffness[i]
            self.cornering_stiffness[i] = c_eq
            self.pneumatic_trail[i] = trail
        self.slip_rms = sig

    @classmethod
    def from_preset(cls, name: str = "sedan", overrides=None, tyre=None,
                    bar_law: str = "relative", **options) -> "RideModel":
        return cls(load_preset(name, overrides), tyre, bar_law, **options)

    def variant(self, **changes) -> "RideModel":
        """The same car with other model options (bar_law, gravity, ...)."""
        opts = {"bar_law": self.bar_law, "gravity": self.gravity,
                "unsprung_inertia": self.unsprung_inertia, "lateral": self.lateral,
                "longitudinal": self.longitudinal, "speed_gains": self.speed_gains,
                "yaw": self.yaw, "driver_preview": self.driver_preview,
                "crossfall": self.crossfall, "gyroscopic": self.gyroscopic,
                "aligning": self.aligning, "steering_lag": self.steering_lag,
                "driver_sample": self.driver_sample, "slip_rms": self.slip_rms,
                "camber": self.camber, "integrator_step": self.integrator_step}
        opts.update(changes)
        return RideModel(self.params, self.tyre, **opts)

    # --------------------------------------------------------------------------------------
    def gravity_stiffness(self) -> tuple[float, float]:
        """(pitch, roll) pendulum stiffness [N m/rad] of the MuJoCo car (negative).

        Pitch theta about the sprung CG moves the wheel centres (z_c = z_wc - h below it)
        by z_c theta along x; the tyre forces act straight below them, so the sprung corner
        loads F_s give +sum F_s (h - z_wc) theta about +y (destabilising). Roll tilts the
        wheels with the body (their slides are fixed to it), so the contact point, at the
        bottom of the tilted wheel, moves by h phi, h the CG height, while the unsprung
        weights move with the wheel centres by -z_c phi: +sum (F_s h + m_u g z_wc) phi
        about +x. Both signs make the stiffness negative."""
        h = self.params.cg_height
        pitch = -float(np.sum(self.sprung_load * (h - self.wheel_centre_height)))
        roll = -float(np.sum(self.sprung_load * h
                             + self.mu * GRAVITY * self.wheel_centre_height))
        return pitch, roll

    def unsprung_inertia_terms(self) -> tuple[float, float]:
        """(pitch, roll) inertia [kg m^2] the MuJoCo car's unsprung bodies add about the
        sprung CG when the car is free to translate horizontally: their lever z_c below
        the CG as a reduced mass, sum m z_c^2 - (sum m z_c)^2 / m_total, plus their own
        inertias (uprights and wheels [I/2, I, I/2] as vehicle.build
        sets them; a wheel's spin inertia does not turn with the body in pitch: its spin
        joint is free). With ``lateral`` the roll lever enters through the sway coupling
        of the mass matrix instead of the reduced mass."""
        zc = self.wheel_centre_height - self.params.cg_height
        m_total = self.params.sprung_mass + float(np.sum(self.mu))
        lever = float(np.sum(self.mu * zc ** 2) - np.sum(self.mu * zc) ** 2 / m_total)
        up = _upright_inertia()
        wheel_x = np.array([self.params.axles[CORNER_AXLE[i]].wheel_spin_inertia / 2
                            for i in range(4)])
        return lever + 4 * up[1], lever + float(np.sum(wheel_x)) + 4 * up[0]

    # --------------------------------------------------------------------------------------
    def _build(self) -> None:
        p, n = self.params, self.n
        S = np.zeros((4, n))
        for i in range(4):
            S[i, :3] = [-1.0, self.x[i], -self.y[i]]
            S[i, 3 + i] = 1.0
        self.S = S
        M = np.zeros((n, n))
        M[0, 0] = p.sprung_mass
        M[1, 1] = p["mass.pitch_inertia"]
        M[2, 2] = p["mass.roll_inertia"]
        M[3:7, 3:7] = np.diag(self.mu)
        zc = self.wheel_centre_height - p.cg_height
        if self.unsprung_inertia:
            d_iyy, d_ixx = self.unsprung_inertia_terms()
            M[1, 1] += d_iyy
            if self.lateral:  # own inertias only: the lever comes with the sway coupling
                m_total = p.sprung_mass + float(np.sum(self.mu))
                d_ixx -= float(np.sum(self.mu * zc ** 2) - np.sum(self.mu * zc) ** 2 / m_total)
            M[2, 2] += d_ixx
        if self.lateral:
            # unsprung lateral position y - z_c phi (wheel centres z_c below the sprung CG)
            M[7, 7] = p.sprung_mass + float(np.sum(self.mu))
            M[2, 7] = M[7, 2] = -float(np.sum(self.mu * zc))
            M[2, 2] += float(np.sum(self.mu * zc ** 2))
        if self.yaw:
            from vehicle.derived import UPRIGHT_INERTIA, WHEEL_TRANSVERSE_INERTIA

            own = 4 * UPRIGHT_INERTIA + WHEEL_TRANSVERSE_INERTIA * float(np.sum(
                [p.axles[CORNER_AXLE[i]].wheel_spin_inertia for i in range(4)]))
            M[8, 8] = p["mass.yaw_inertia"] + float(np.sum(self.mu * (self.x ** 2
                                                                     + self.y ** 2))) + own
            M[7, 8] = M[8, 7] = float(np.sum(self.mu * self.x))
            M[2, 8] = M[8, 2] = -float(np.sum(self.mu * self.x * zc))
        if self.integrator_step > 0:
            # MuJoCo's implicitfast step h: the suspension dampers act on the velocity at
            # the end of the step (implicit), half a step ahead of the forces they join, an
            # inertia c h / 2 on each travel; the kernel's tyre damper on the one at its
            # start, half a step behind, -ct h / 2 on each tyre deflection (module docstring)
            h = self.integrator_step
            for i in range(4):
                M[:7, :7] += 0.5 * h * self.c[i] * np.outer(S[i, :7], S[i, :7])
                M[3 + i, 3 + i] -= 0.5 * h * self.ct
        self.M = M
        K = S.T @ np.diag(self.k) @ S
        if self.gravity:
            k_pitch, k_roll = self.gravity_stiffness()
            K[1, 1] += k_pitch
            K[2, 2] += k_roll
        C = S.T @ np.diag(self.c) @ S
        Bb = np.zeros((n, 2))
        for j in range(2):
            d = S[2 * j] - S[2 * j + 1]          # s_l - s_r = d . x
            if self.bar_law == "relative":
                K += self.k_bar[j] * np.outer(d, d)
            else:
                # (1): the bar sees -t phi + rb (rb = t arctan(Z_rp,road / t), left minus right)
                d_body = np.zeros(n)
                d_body[2] = -self.track[j]
                K += self.k_bar[j] * np.outer(d, d_body)
                Bb[:, j] = -self.k_bar[j] * d
        K[3:7, 3:7] += self.kt * np.eye(4)
        C[3:7, 3:7] += self.ct * np.eye(4)
        self.K, self.C = K, C
        self.Bk = np.zeros((n, 4))
        self.Bk[3:7] = self.kt * np.eye(4)
        self.Bc = np.zeros((n, 4))
        self.Bc[3:7] = self.ct * np.eye(4)
        self.Bb = Bb
        self.Bu = np.hstack([self.Bk, self.Bc, Bb])
        if self.crossfall:
            # the normal force tilts with the road's crossfall (zr_l - zr_r) / t under the
            # axle: a lateral force -F_z0 g_y through the wheel centre (module docstring)
            zc = self.wheel_centre_height - p.cg_height
            for i in range(4):
                j = CORNER_AXLE[i]
                e = np.zeros(n)
                e[7], e[2] = 1.0, p.cg_height
                if self.yaw:
                    e[8] = self.x[i]
                k = self.static_load[i] / self.track[j]
                self.Bu[:, 2 * j] -= k * e
                self.Bu[:, 2 * j + 1] += k * e
        # lateral: contact point at ground level h below the sprung CG, y_P = y + h phi
        G = np.zeros((n, 4))
        if self.lateral:
            G[7, :] = 1.0
            G[2, :] = p.cg_height
        if self.yaw:
            G[8, :] = self.x
        self.G = G
        # where the lateral forces act on the car (G: where the slip velocity is taken)
        Gf = G.copy()
        if self.aligning:
            Gf[8, :] -= self.pneumatic_trail
        self.G_force = Gf
        if self.camber:
            # camber gamma_i = phi - (zr_l - zr_r) / t under the axle (the wheels tilt with
            # the body, the normal with the road): thrust c_g gamma at the contact point
            # (G, no trail) and moment m_g gamma in yaw
            for i in range(4):
                j = CORNER_AXLE[i]
                q = self.camber_stiffness[i] * G[:, i]
                if self.yaw:
                    q = q.copy()
                    q[8] += self.camber_moment[i]
                self.K[:, 2] -= q
                self.Bu[:, 2 * j] -= q / self.track[j]
                self.Bu[:, 2 * j + 1] += q / self.track[j]

    def slip_velocity_terms(self, speed: float) -> tuple[np.ndarray, np.ndarray]:
        """(Gq, Gv), each (n, 4): the tyres' lateral slip velocity v_s = Gv^T q' + Gq^T q
        (without ``yaw``: Gv = G, Gq = 0; with it -V psi; with ``driver_preview`` the
        front wheels' -V delta of the linearised path follower, module docstring)."""
        V = abs(speed)
        Gq = np.zeros((self.n, 4))
        Gv = self.G.copy()
        if self.yaw:
            Gq[8, :] = -V
        if self.driver_preview is not None and V > 0 and not self.steer_states:
            dq, dv = self.driver_steer_terms(V)
            for i in range(4):
                if CORNER_AXLE[i] == 0:
                    Gq[:, i] -= V * dq
                    Gv[:, i] -= V * dv
        return Gq, Gv

    @property
    def steer_states(self) -> int:
        """Number of steering states at the end of the state vector: the driver's sample
        delay (1, with ``driver_sample``) and the steer servo's lag (2, with ``steering_lag``)."""
        return (1 if self.driver_sample > 0 else 0) + (2 if self.steering_lag else 0)

    def _steering_dynamics(self, speed: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(E, d, cmd), over z = [q (n), q' (n), e (steer_states)]: the steering states'
        equation e' = E z (without the aligning moments' share, :meth:`_add_steering`),
        the actual front road-wheel angle delta = d . z and the command the servo
        receives, cmd . z (module docstring, "Steering")."""
        n, ne = self.n, self.steer_states
        dq, dv = self.driver_steer_terms(speed)
        E = np.zeros((ne, 2 * n + ne))
        cmd = np.zeros(2 * n + ne)           # the command the steer servo receives
        cmd[:n] = dq
        k = 0
        if self.driver_sample > 0:
            # dv . q' one sample T old, first-order Pade: w' = (2 / T)(dv . q' - w),
            # delayed = 2 w - dv . q'. The course's -V psi / V = -psi is also one sample
            # old while the heading it cancels is predicted: the command has
            # -g (psi(t) - psi(t - T)) = -g T psi' at t - T / 2, half delayed, half not
            T = self.driver_sample
            g_t = -dq[7] * self.driver_preview * T           # the follower's gain g, times T
            dv = dv.copy()
            dv[8] -= g_t / 2.0
            E[0, n:2 * n] = 2.0 / T * dv
            E[0, 2 * n] = -2.0 / T
            cmd[n:2 * n] = -dv
            cmd[n + 8] -= g_t / 2.0
            cmd[2 * n] = 2.0
            k = 1
        else:
            cmd[n:2 * n] = dv
        if not self.steering_lag:
            return E, cmd, cmd
        w, zeta = steering_servo_dynamics(self.params)
        # delta'' = w^2 (cmd - delta) - 2 zeta w delta'
        E[k, 2 * n + k + 1] = 1.0
        E[k + 1] = w * w * cmd
        E[k + 1, 2 * n + k] -= w * w
        E[k + 1, 2 * n + k + 1] -= 2.0 * zeta * w
        d = np.zeros(2 * n + ne)
        d[2 * n + k] = 1.0
        return E, d, cmd

    def _add_steering(self, A: np.ndarray, B: np.ndarray, Minv: np.ndarray,
                      Gf: np.ndarray, speed: float) -> tuple[np.ndarray, np.ndarray]:
        """A, B with the steering states appended; the front wheels' slip velocity gets
        -V delta (forces through Gf (nq, 4) and the damping, tyre states directly)."""
        ne = self.steer_states
        if not ne:
            return A, B
        nq, ns = self.nq, A.shape[0]
        V = abs(speed)
        E = self._steering_dynamics(V)[0]
        A2 = np.zeros((ns + ne, ns + ne))
        A2[:ns, :ns] = A
        for j in range(ne):
            A2[ns + j] = self._expand(E[j], ns + ne)
        vs = -V * self.steer_row(V, ns + ne)   # the front wheels' added slip velocity
        damp = self.low_speed_damping(V) + self.carcass_damping
        for i in range(4):
            if CORNER_AXLE[i] == 0:
                A2[nq:2 * nq] -= damp[i] * np.outer(Minv @ Gf[:, i], vs)
                A2[2 * nq + i] += vs
        if self.steering_lag and self.aligning:
            # the front aligning moments Mz = -t Fy turn the steered corners against the
            # servo (its yield Mz / kp): delta'' += mean(Mz_fl, Mz_fr) / J
            F = self.lateral_force_rows(V, ns + ne)
            front = [i for i in range(4) if CORNER_AXLE[i] == 0]
            mz = -sum(self.pneumatic_trail[i] * F[i] for i in front) / len(front)
            A2[ns + ne - 1] += mz / steered_inertia(self.params)
        if self.steering_lag and self.gyroscopic:
            # a rolling wheel's spin momentum H_w (along +y) turns with the body's roll rate:
            # the steer hinge must give it the moment H_w phi' about z (d/dt H = w x H), so
            # the servo yields by it: delta'' -= H_w phi' / J
            i = CORNER_AXLE.index(0)
            h_w = (self.params.axles[0].wheel_spin_inertia * V
                   / (float(self.tyre.unloaded_radius) - self.static_deflection[i] / 3.0))
            A2[ns + ne - 1, nq + 2] -= h_w / steered_inertia(self.params)
        return A2, np.vstack([B, np.zeros((ne, B.shape[1]))])

    def _expand(self, row: np.ndarray, ns: int) -> np.ndarray:
        """A row over [q (n), q' (n), steering states] as a row over the whole state (ns),
        whose steering states are its last ones."""
        n, nq, ne = self.n, self.nq, self.steer_states
        out = np.zeros(ns)
        out[:n], out[nq:nq + n] = row[:n], row[n:2 * n]
        if ne:
            out[ns - ne:] = row[2 * n:]
        return out

    def slip_velocity_rows(self, speed: float, ns: int) -> np.ndarray:
        """(4, ns): the tyres' lateral slip velocity v_s = R X over the whole state of
        :meth:`state_space` (ns its size)."""
        n, nq = self.n, self.nq
        gq, gv = self.slip_velocity_terms(speed)
        R = np.zeros((4, ns))
        R[:, :n], R[:, nq:nq + n] = gq.T, gv.T
        if self.steer_states:            # else the driver is in gq, gv
            delta = self.steer_row(speed, ns)
            for i in range(4):
                if CORNER_AXLE[i] == 0:
                    R[i] -= abs(speed) * delta
        return R

    def lateral_force_rows(self, speed: float, ns: int) -> np.ndarray:
        """(4, ns): the lateral tyre forces' state part Fy = F X + D zr (ISO-W) over the
        whole state: the slip force of :meth:`slip_force_rows` and, with ``camber``, the
        camber thrust c_g phi (its road part c_g (zr_r - zr_l) / t: :meth:`camber_road_terms`)."""
        F = self.slip_force_rows(speed, ns)
        F[:, 2] += self.camber_stiffness
        return F

    def camber_road_terms(self) -> np.ndarray:
        """(4, 4): the camber thrust of each wheel (rows) per unit road height under each
        wheel (columns): -c_g / t on the axle's left wheel, +c_g / t on its right one."""
        D = np.zeros((4, 4))
        for i in range(4):
            j = CORNER_AXLE[i]
            D[i, 2 * j] = -self.camber_stiffness[i] / self.track[j]
            D[i, 2 * j + 1] = self.camber_stiffness[i] / self.track[j]
        return D

    def slip_force_rows(self, speed: float, ns: int) -> np.ndarray:
        """(4, ns): the lateral tyre forces of the slips, Fy = F X (ISO-W) over the whole
        state, Fy = -(C - c_y V) / sigma u_y - (c_y + c_low) v_s (:meth:`state_space`)."""
        V = abs(speed)
        damp = self.low_speed_damping(speed) + self.carcass_damping
        F = -damp[:, None] * self.slip_velocity_rows(speed, ns)
        for i in range(4):
            F[i, 2 * self.nq + i] = -(self.cornering_stiffness[i]
                                      - self.carcass_damping[i] * V) / self.relaxation_length[i]
        return F

    def steer_row(self, speed: float, ns: int) -> np.ndarray:
        """(ns,): the front road-wheel angle delta = row . X (the driver's command, or
        the steer servo's output with ``steering_lag``)."""
        if self.steer_states:
            return self._expand(self._steering_dynamics(speed)[1], ns)
        return self._expand(np.concatenate(self.driver_steer_terms(speed)), ns)

    def steer_command_row(self, speed: float, ns: int) -> np.ndarray:
        """(ns,): the driver's front road-wheel angle command as the steer servo receives
        it (with ``driver_sample``, its velocity terms one sample old), row . X."""
        if self.steer_states:
            return self._expand(self._steering_dynamics(speed)[2], ns)
        return self._expand(np.concatenate(self.driver_steer_terms(speed)), ns)

    def driver_steer_terms(self, speed: float) -> tuple[np.ndarray, np.ndarray]:
        """(dq, dv), each (n,): the linearised path follower's front road-wheel angle
        delta = dq . q + dv . q' (module docstring, ``driver_preview``; zero without it)."""
        V = abs(speed)
        dq, dv = np.zeros(self.n), np.zeros(self.n)
        if self.driver_preview is None or not V > 0:
            return dq, dv
        from vehicle.derived import derive

        p = self.params
        D = self.driver_preview
        g = 2.0 * (p.wheelbase + max(derive(p, self.tyre).understeer_gradient, 0.0)
                   * V * V) / D
        m_tot = p.sprung_mass + float(np.sum(self.mu))
        zc = self.wheel_centre_height - p.cg_height
        # delta = g (-(y - b psi) / D - psi - (v_y,CG - V psi - b psi') / V)
        dq[7], dq[8] = -g / D, g * p.b / D
        dv[7] = -g / V
        dv[2] = g * float(np.sum(self.mu * zc)) / m_tot / V
        dv[8] = g * (p.b - float(np.sum(self.mu * self.x)) / m_tot) / V
        return dq, dv

    def spin_momentum(self, speed: float) -> float:
        """Sum over the wheels of their spin angular momentum I_w V / r_e [N m s] at
        ``speed`` (r_e = R0 - delta0 / 3, the kernel's effective rolling radius)."""
        r0 = float(self.tyre.unloaded_radius)
        iw = np.array([self.params.axles[CORNER_AXLE[i]].wheel_spin_inertia
                       for i in range(4)])
        return float(np.sum(iw / (r0 - self.static_deflection / 3.0))) * abs(speed)

    def velocity_matrix(self, speed: float) -> np.ndarray:
        """The (n, n) matrix of the velocity terms: the damping C plus, with
        ``gyroscopic``, the wheels' spin gyroscope (module docstring): a roll moment
        +H psi' and a yaw moment -H phi' on the car, H = :meth:`spin_momentum`."""
        C = self.C.copy()
        if self.gyroscopic:
            H = self.spin_momentum(speed)
            C[2, 8] -= H
            C[8, 2] += H
        return C

    def low_speed_damping(self, speed: float) -> float:
        """Lateral slip damping [N s/m] per wheel of vehicle.contact at ``speed``."""
        v_low = self.params["tyre.low_speed"]
        if abs(speed) >= v_low:
            return 0.0
        return self.params["tyre.low_speed_damping"] * 0.5 * (1 + math.cos(math.pi * abs(speed)
                                                                         / v_low))

    def state_space(self, speed: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """(A, B) of X' = A X + B u, X = [q, q'] (+ the four tyre lateral deflections with
        ``lateral``; + the four longitudinal deflections and the speed controller's
        integral with ``longitudinal``), q the :attr:`nq` coordinates, u = INPUTS (10).
        ``speed`` matters with ``lateral`` and ``longitudinal`` only."""
        if self.longitudinal:
            return self._longitudinal_state_space(speed)
        n = self.n
        Minv = np.linalg.inv(self.M)
        A = np.block([[np.zeros((n, n)), np.eye(n)],
                      [-Minv @ self.K, -Minv @ self.velocity_matrix(speed)]])
        B = np.vstack([np.zeros((n, 10)), Minv @ self.Bu])
        if not self.lateral:
            return A, B
        # u_y' = v_P - (V / sigma) u_y,  F_y = -(C_alpha / sigma) u_y - c_y u_y' - c_low v_P
        #      = -(C_alpha - c_y V) / sigma u_y - (c_y + c_low) v_P   (c_y carcass damping)
        G, sig, ca, cy = self.G_force, self.relaxation_length, self.cornering_stiffness, \
            self.carcass_damping
        c_low = self.low_speed_damping(speed)
        Gq, Gv = self.slip_velocity_terms(speed)
        A2 = np.zeros((2 * n + 4, 2 * n + 4))
        A2[:2 * n, :2 * n] = A
        A2[n:2 * n, :n] -= Minv @ G @ np.diag(c_low + cy) @ Gq.T
        A2[n:2 * n, n:2 * n] -= Minv @ G @ np.diag(c_low + cy) @ Gv.T
        A2[n:2 * n, 2 * n:] = Minv @ G @ np.diag(-(ca - cy * abs(speed)) / sig)
        A2[2 * n:, :n] = Gq.T
        A2[2 * n:, n:2 * n] = Gv.T
        A2[2 * n:, 2 * n:] = np.diag(-abs(speed) / sig)
        B2 = np.vstack([B, np.zeros((4, 10))])
        return self._add_steering(A2, B2, Minv, G, speed)

    def longitudinal_terms(self, speed: float) -> dict:
        """Per wheel, the linearised longitudinal tyre of vehicle.contact at ``speed``:
        slip stiffness ``c_kappa`` [N], relaxation length ``sigma`` [m], carcass damping
        ``c_x`` [N s/m], effective rolling radius ``r_e`` = R0 - delta0 / 3 [m],
        ``d_my_d_fz`` (rolling resistance moment per newton of load, [m]), spin inertia
        ``i_w`` and drive split ``drive`` (module docstring, "Longitudinal")."""
        from vehicle.contact import carcass_damping
        from vehicle.derived import drive_split

        p, t = self.params, self.tyre
        zeta = p["tyre.carcass_damping_ratio"] if p["tyre.transient"] else 0.0
        split = drive_split(p)
        out = {k: np.zeros(4) for k in ("c_kappa", "sigma", "c_x", "r_e", "d_my_d_fz", "i_w",
                                         "drive")}
        r0 = float(t.unloaded_radius)
        for i in range(4):
            fz0, side = float(self.static_load[i]), CORNER_SIDE[i]
            ax = p.axles[CORNER_AXLE[i]]
            ck = float(t.slip_stiffness(fz0, side))
            sig = float(np.asarray(t.relaxation_lengths(fz0, side)).reshape(-1)[0])
            dfz = 0.01 * fz0
            my = [float(np.atleast_2d(t.forces(fz, 0.0, 0.0, 0.0, max(abs(speed), 1.0), 1.0,
                                                side))[0, 3]) for fz in (fz0 + dfz, fz0 - dfz)]
            out["c_kappa"][i], out["sigma"][i] = ck, sig
            out["c_x"][i] = carcass_damping(ck, sig, ax.wheel_spin_inertia / r0 ** 2, zeta)
            out["r_e"][i] = effective_rolling_radius(r0, self.static_deflection[i])
            out["d_my_d_fz"][i] = (my[0] - my[1]) / (2 * dfz)
            out["i_w"][i] = ax.wheel_spin_inertia
            out["drive"][i] = split[CORNER_AXLE[i]] / 2.0
        return out

    def _longitudinal_state_space(self, speed: float) -> tuple[np.ndarray, np.ndarray]:
        """State space with the longitudinal option (module docstring, "Longitudinal")."""
        V = abs(speed)
        if not V > 0:
            raise ValueError("the longitudinal option needs speed > 0 (slips are undefined at "
                             "rest)")
        p, n, N = self.params, self.n, self.nq
        iX, iphi = n, n + 1 + np.arange(4)
        lt = self.longitudinal_terms(V)
        h = p.cg_height
        zc = self.wheel_centre_height - h
        m_tot = p.sprung_mass + float(np.sum(self.mu))
        M = np.zeros((N, N))
        M[:n, :n] = self.M
        M[iX, iX] = m_tot
        M[iX, 1] = M[1, iX] = float(np.sum(self.mu * zc))
        M[1, 1] += float(np.sum(self.mu * zc ** 2)) + float(np.sum(lt["i_w"]))
        if self.unsprung_inertia:  # own inertias only: the lever comes with the x coupling
            M[1, 1] -= float(np.sum(self.mu * zc ** 2) - np.sum(self.mu * zc) ** 2 / m_tot)
        for i in range(4):
            M[iphi[i], iphi[i]] = M[iphi[i], 1] = M[1, iphi[i]] = lt["i_w"][i]
        K = np.zeros((N, N))
        K[:n, :n] = self.K
        C = np.zeros((N, N))
        C[:n, :n] = self.velocity_matrix(V)
        Bu = np.zeros((N, 10))
        Bu[:n] = self.Bu
        nl = 4 if self.lateral else 0
        nw = nl + 5
        iu, ie = nl + np.arange(4), nl + 4
        Pq, Pv, Pw, Pu = (np.zeros((N, N)), np.zeros((N, N)), np.zeros((N, nw)),
                          np.zeros((N, 10)))
        Wq, Wv, Ww, Wu = (np.zeros((nw, N)), np.zeros((nw, N)), np.zeros((nw, nw)),
                          np.zeros((nw, 10)))
        if self.lateral:
            G = np.zeros((N, 4))
            G[:n] = self.G_force
            Gq, Gv = np.zeros((N, 4)), np.zeros((N, 4))
            Gq[:n], Gv[:n] = self.slip_velocity_terms(V)
            sig, ca, cy = (self.relaxation_length, self.cornering_stiffness,
                           self.carcass_damping)
            damp = np.diag(self.low_speed_damping(V) + cy)
            Pq -= G @ damp @ Gq.T
            Pv -= G @ damp @ Gv.T
            Pw[:, :4] = G @ np.diag(-(ca - cy * V) / sig)
            Wq[:4] = Gq.T
            Wv[:4] = Gv.T
            Ww[:4, :4] = np.diag(-V / sig)
        kp, ki = self.speed_gains
        kappa_cg = float(np.sum(self.mu * zc)) / m_tot
        r0 = float(self.tyre.unloaded_radius)
        for i in range(4):
            re, sig, cx = lt["r_e"][i], lt["sigma"][i], lt["c_x"][i]
            omega0 = V / re
            r_l = self.wheel_centre_height[i]
            fz0 = self.static_load[i]
            # slip velocity V_sx = X' - h theta' - r_e (phi_i' + theta') + omega0 / 3 (zr - zw)
            vq, vv, vu = np.zeros(N), np.zeros(N), np.zeros(10)
            vq[3 + i] = -omega0 / 3.0
            vv[iX], vv[1], vv[iphi[i]] = 1.0, -(h + re), -re
            if self.yaw:          # the contact point's forward speed in yaw: -y_i psi'
                vv[8] = -self.y[i]
            vu[i] = omega0 / 3.0
            # Fx = (C / sigma - c_x V / sigma) u_x - c_x V_sx, at the contact point
            e_f = np.zeros(N)
            e_f[iX], e_f[1], e_f[iphi[i]] = 1.0, -h, -r_l
            if self.yaw:
                e_f[8] = -self.y[i]
                Pu[8, 4 + i] += self.y[i] * fz0 / V
            Pw[:, iu[i]] += (lt["c_kappa"][i] - cx * V) / sig * e_f
            Pq -= cx * np.outer(e_f, vq)
            Pv -= cx * np.outer(e_f, vv)
            Pu -= cx * np.outer(e_f, vu)
            Wq[iu[i]], Wv[iu[i]], Wu[iu[i]] = -vq, -vv, -vu
            Ww[iu[i], iu[i]] = -V / sig
            # the normal force follows the road slope s = zr' / V under the wheel
            Pu[iX, 4 + i] += -fz0 / V
            Pu[1, 4 + i] += (h - r_l) * fz0 / V
            # rolling resistance moment on the wheel: d My / d Fz times the load change
            e_m = np.zeros(N)
            e_m[1], e_m[iphi[i]] = 1.0, 1.0
            fq, fv, fu = np.zeros(N), np.zeros(N), np.zeros(10)
            fq[3 + i], fv[3 + i], fu[i], fu[4 + i] = -self.kt, -self.ct, self.kt, self.ct
            Pq += lt["d_my_d_fz"][i] * np.outer(e_m, fq)
            Pv += lt["d_my_d_fz"][i] * np.outer(e_m, fv)
            Pu += lt["d_my_d_fz"][i] * np.outer(e_m, fu)
            # the driver's PI speed control: torque m r0 (kp e + ki int e) on the driven
            # wheels, e = -(the whole car's forward speed change)
            g = lt["drive"][i] * m_tot * r0
            Pv[iphi[i], iX] -= g * kp
            Pv[iphi[i], 1] -= g * kp * kappa_cg
            Pw[iphi[i], ie] += g * ki
        Wv[ie, iX], Wv[ie, 1] = -1.0, -kappa_cg
        Minv = np.linalg.inv(M)
        A = np.zeros((2 * N + nw, 2 * N + nw))
        A[:N, N:2 * N] = np.eye(N)
        A[N:2 * N, :N] = Minv @ (Pq - K)
        A[N:2 * N, N:2 * N] = Minv @ (Pv - C)
        A[N:2 * N, 2 * N:] = Minv @ Pw
        A[2 * N:, :N], A[2 * N:, N:2 * N], A[2 * N:, 2 * N:] = Wq, Wv, Ww
        B = np.vstack([np.zeros((N, 10)), Minv @ (Bu + Pu), Wu])
        Gf = np.zeros((N, 4))
        Gf[:n] = self.G_force
        return self._add_steering(A, B, Minv, Gf, V)

    # ------------------------------------------------------- frequency responses --------
    def wheel_frequency_response(self, f, outputs, speed: float = 0.0, seat=None):
        """H (n_out, 4, n_f) per unit road height under each wheel (module function)."""
        return wheel_frequency_response(self, f, outputs, speed, seat)

    def track_frequency_response(self, f, outputs, speed: float, roughness, seat=None):
        """H (n_out, 2, n_f) per unit height of each track of ``roughness``."""
        return track_frequency_response(self, f, outputs, speed, roughness, seat)

    def road_frequency_response(self, f, outputs, speed: float, roughness, seat=None,
                                reference: str = "fl"):
        """H (n_out, n_f) of a one-input road per unit height under ``reference``."""
        return road_frequency_response(self, f, outputs, speed, roughness, seat, reference)

    def response_psd(self, f, outputs, speed: float, roughness, seat=None):
        """Output PSDs (n_out, n_f) over ``roughness`` at ``speed``."""
        return response_psd(self, f, outputs, speed, roughness, seat)

    def rms_over_road(self, outputs, speed: float, roughness, seat=None, weighting=None):
        """Closed-form RMS {output: value} over ``roughness`` at ``speed``."""
        return rms_over_road(self, outputs, speed, roughness, seat, weighting)

    def linearised_for_road(self, speed: float, roughness, tol: float = 1e-3,
                            max_iterations: int = 20) -> "RideModel":
        """The same model with its lateral tyres linearised at the slip level they reach
        over ``roughness`` at ``speed`` (module docstring, "Tyre at a slip level"): the
        fixed point slip_rms_i = RMS(Fy_i) / C_eq,i(slip_rms_i), RMS(Fy_i) the closed form
        over the road; iterated until the slip r.m.s. changes by less than ``tol``
        (relative). Needs ``lateral``."""
        if not self.lateral:
            raise ValueError("linearised_for_road needs lateral=True (the lateral tyre)")
        outs = [f"fy_slip_{c}" for c in CORNERS]
        model = self
        sig = np.zeros(4) if self.slip_rms is None else self.slip_rms
        for _ in range(max_iterations):
            rms = model.rms_over_road(outs, speed, roughness)
            new = np.array([rms[o] for o in outs]) / model.cornering_stiffness
            done = np.all(np.abs(new - sig) <= tol * np.maximum(new, 1e-12))
            sig = new
            model = self.variant(slip_rms=sig)
            if done:
                return model
        raise RuntimeError(f"linearised_for_road: the slip r.m.s. did not converge in "
                           f"{max_iterations} iterations (last {sig})")

    # --------------------------------------------------------------------------------------
    def _energy(self, v: np.ndarray) -> dict:
        """Kinetic-energy share of each label's coordinate in displacement shape v."""
        m = np.diag(self.M)
        e = {"heave": m[0] * abs(v[0]) ** 2, "pitch": m[1] * abs(v[1]) ** 2,
             "roll": m[2] * abs(v[2]) ** 2}
        for j, axle in enumerate(("front", "rear")):
            vl, vr = v[3 + 2 * j], v[4 + 2 * j]
            mw = m[3 + 2 * j]
            e[f"hop_{axle}"] = mw * abs(vl + vr) ** 2 / 2
            e[f"tramp_{axle}"] = mw * abs(vl - vr) ** 2 / 2
        if self.lateral:
            e["sway"] = m[7] * abs(v[7]) ** 2
        if self.yaw:
            e["yaw"] = m[8] * abs(v[8]) ** 2
        total = sum(e.values())
        return {k: float(val / total) for k, val in e.items()}

    @staticmethod
    def _assign(energies: list[dict]) -> list[str]:
        """Unique labels: greedy on the largest energy share first."""
        pairs = sorted(((e[lab], i, lab) for i, e in enumerate(energies) for lab in e),
                       reverse=True)
        out: dict[int, str] = {}
        used = set()
        for _, i, lab in pairs:
            if i in out or lab in used:
                continue
            out[i] = lab
            used.add(lab)
        return [out.get(i, f"mode{i}") for i in range(len(energies))]

    def modes(self, damped: bool = False, speed: float = 0.0) -> list[Mode]:
        """The oscillatory modes, sorted by frequency; see the module docstring.

        Undamped: K v = w^2 M v of the vertical model (with ``lateral`` the sway DOF has no
        stiffness of its own without the tyre states, so the undamped modes are those of
        ``variant(lateral=False)``). Damped: complex eigenvalues of A(speed)."""
        if not damped:
            if self.lateral or self.longitudinal:
                return self.variant(lateral=False, longitudinal=False).modes()
            if np.allclose(self.K, self.K.T):
                w2, V = scipy.linalg.eigh(self.K, self.M)
            else:
                w2, V = scipy.linalg.eig(self.K, self.M)
                order = np.argsort(w2.real)
                w2, V = w2.real[order], V.real[:, order]
                V = V / np.sqrt(np.einsum("ij,ij->j", V, self.M @ V))
            energies = [self._energy(V[:, j]) for j in range(self.n)]
            labels = self._assign(energies)
            return [Mode(labels[j], math.sqrt(w2[j]) / (2 * math.pi),
                         math.sqrt(w2[j]) / (2 * math.pi), 0.0, V[:, j], energies[j])
                    for j in range(self.n)]
        A, _ = self.state_space(speed)
        lam, V = np.linalg.eig(A)
        keep = np.nonzero(lam.imag > 1e-6)[0]
        keep = keep[np.argsort(np.abs(lam[keep]))]
        energies = [self._energy(V[:self.n, j]) for j in keep]
        labels = self._assign(energies)
        out = []
        for k, j in enumerate(keep):
            wn = abs(lam[j])
            out.append(Mode(labels[k], wn / (2 * math.pi), lam[j].imag / (2 * math.pi),
                            -lam[j].real / wn, V[:self.n, j], energies[k]))
        return out

    def frequencies(self, damped: bool = False, speed: float = 0.0) -> dict[str, float]:
        """{label: Hz} (undamped natural frequencies, or |lambda| / 2 pi when damped)."""
        return {m.label: m.frequency_hz for m in self.modes(damped, speed)}

    def mode(self, label: str, damped: bool = False, speed: float = 0.0) -> Mode:
        for m in self.modes(damped, speed):
            if m.label == label:
                return m
        raise KeyError(f"no mode {label!r}")

    # --------------------------------------------------------------------------------------
    def static_response(self, zr) -> np.ndarray:
        """Static displacement x (7,) for constant road heights zr (4,) under the wheels
        (the vertical model: a constant road gives no lateral force)."""
        m = self.variant(lateral=False, longitudinal=False) if (
            self.lateral or self.longitudinal) else self
        zr = np.asarray(zr, dtype=float)
        rb = m._bar_input(zr[None, :])[0]
        return np.linalg.solve(m.K, m.Bk @ zr + m.Bb @ rb)

    def travels(self, x) -> np.ndarray:
        """Suspension travels s (4,) [or (n, 4)] of displacement(s) x (first 7 DOFs)."""
        return np.asarray(x)[..., :7] @ self.S[:, :7].T

    def _bar_input(self, zr: np.ndarray) -> np.ndarray:
        """rb (n, 2): t arctan((h_l - h_r) / t) per axle (used by the paper law only)."""
        out = np.zeros((zr.shape[0], 2))
        for j in range(2):
            out[:, j] = self.track[j] * np.arctan((zr[:, 2 * j] - zr[:, 2 * j + 1])
                                                  / self.track[j])
        return out

    def road_inputs(self, road: Road, time: np.ndarray, speed: float = 0.0, x0: float = 0.0,
                    x_path=None, dx: float = 1e-4) -> np.ndarray:
        """Input samples u (n, 10) (INPUTS) at ``time``: the road under each wheel centre.

        ``x_path``: sprung-CG x [m] at ``time`` (array) or a function of time, with its speed
        by finite difference; default x0 + speed t."""
        t = np.asarray(time, dtype=float)
        if x_path is None:
            xc = x0 + speed * t
            vc = np.full_like(t, speed)
        else:
            xc = np.asarray(x_path(t) if callable(x_path) else x_path, dtype=float)
            vc = np.gradient(xc, t)
        zr = np.empty((t.size, 4))
        zr_rate = np.empty((t.size, 4))
        for i in range(4):
            xi = xc + self.x[i]
            zr[:, i] = road.height(xi, self.y[i])
            slope = (road.height(xi + dx, self.y[i]) - road.height(xi - dx, self.y[i])) / (2 * dx)
            zr_rate[:, i] = slope * vc
        return np.hstack([zr, zr_rate, self._bar_input(zr)])

    def simulate(self, road: Road, speed: float, duration: float, dt: float = 0.001,
                 x0: float = 0.0, x_path=None, initial=None) -> Result:
        """Time response over ``road`` (see the module docstring). ``x_path``: optional
        function of time giving the sprung-CG x (e.g. a measured one; the lateral tyre
        still uses ``speed``). ``initial``: the initial state X0 or its leading part (e.g.
        the 7 displacements); default the static state on a flat road."""
        n = int(round(duration / dt)) + 1
        t = np.arange(n) * dt
        if x_path is not None and not callable(x_path):
            raise ValueError("x_path: give a function of time for simulate()")
        u = self.road_inputs(road, t, speed, x0, x_path)
        X = self.integrate(t, u, initial, speed)
        return self.result(t, X, u, x_path(t) if x_path is not None else x0 + speed * t,
                           meta={"model": "ride", "dofs": list(self.dofs),
                                 "bar_law": self.bar_law, "gravity": self.gravity,
                                 "unsprung_inertia": self.unsprung_inertia,
                                 "lateral": self.lateral, "longitudinal": self.longitudinal,
                                 "yaw": self.yaw, "crossfall": self.crossfall,
                                 "driver_preview": self.driver_preview, "speed": speed,
                                 "dt": dt})

    def integrate(self, t: np.ndarray, u: np.ndarray, initial=None,
                  speed: float = 0.0) -> np.ndarray:
        """States X (n, ns) for inputs u (n, 10) linear between the (uniform) samples t."""
        A, B = self.state_space(speed)
        dt = float(t[1] - t[0])
        if not np.allclose(np.diff(t), dt, rtol=1e-9, atol=1e-12):
            raise ValueError("integrate needs uniformly spaced time samples")
        ns, ni = A.shape[0], B.shape[1]
        # first-order hold: expm of [[A, B, 0], [0, 0, I], [0, 0, 0]] dt, then
        # x_{k+1} = Phi x_k + G1 u_k + G2 (u_{k+1} - u_k)
        Z = np.zeros((ns + 2 * ni, ns + 2 * ni))
        Z[:ns, :ns] = A * dt
        Z[:ns, ns:ns + ni] = B * dt
        Z[ns:ns + ni, ns + ni:] = np.eye(ni)
        E = scipy.linalg.expm(Z)
        Phi, G1, G2 = E[:ns, :ns], E[:ns, ns:ns + ni], E[:ns, ns + ni:]
        X = np.zeros((t.size, ns))
        if initial is not None:
            init = np.asarray(initial, dtype=float)
            X[0, :init.size] = init
        drive = u[:-1] @ (G1 - G2).T + u[1:] @ G2.T
        PhiT = Phi.T
        for k in range(t.size - 1):
            X[k + 1] = X[k] @ PhiT + drive[k]
        return X

    def result(self, t, X, u, x_cg, meta=None) -> Result:
        """vehicle.results channels from states X and inputs u."""
        n, nq = self.n, self.nq
        x, v = X[:, :n], X[:, nq:nq + n]
        s = x @ self.S.T
        zr, zr_rate = u[:, :4], u[:, 4:8]
        defl = zr - x[:, 3:7]
        fz = self.static_load + self.kt * defl + self.ct * (zr_rate - v[:, 3:7])
        ch = {"time": np.asarray(t, dtype=float).copy(),
              "x": np.broadcast_to(np.asarray(x_cg, dtype=float), t.shape).copy(),
              "heave": x[:, 0].copy(), "pitch": x[:, 1].copy(), "roll": x[:, 2].copy(),
              "pitch_rate": v[:, 1].copy(), "roll_rate": v[:, 2].copy(),
              "heave_rate": v[:, 0].copy()}
        if self.yaw:
            ch["yaw"] = x[:, 8].copy()
        if self.lateral:
            ch["y"] = x[:, 7].copy()
            speed = (meta or {}).get("speed", 0.0)
            fy = X @ self.lateral_force_rows(speed, X.shape[1]).T + zr @ \
                self.camber_road_terms().T
            if self.driver_preview is not None:
                ch["steer"] = X @ self.steer_row(speed, X.shape[1])
                ch["steer_command"] = X @ self.steer_command_row(speed, X.shape[1])
        for i, c in enumerate(CORNERS):
            ch[f"travel_{c}"] = s[:, i].copy()
            ch[f"fz_{c}"] = fz[:, i].copy()
            ch[f"deflection_{c}"] = self.static_deflection[i] + defl[:, i]
            ch[f"zw_{c}"] = x[:, 3 + i].copy()
            ch[f"zr_{c}"] = zr[:, i].copy()
            if self.lateral:
                ch[f"fy_{c}"] = fy[:, i].copy()
        return Result(channels=ch, meta=dict(meta or {}))



# ------------------------------------------------------------------------------------------
# Frequency responses and random-road RMS (module docstring: "Frequency responses")
# ------------------------------------------------------------------------------------------
def output_names() -> tuple[str, ...]:
    """The outputs :meth:`RideModel.wheel_frequency_response` knows (the lateral ones need
    the options that have them: ``sway`` and ``fy_c`` ``lateral``, ``yaw`` ``yaw``,
    ``steer`` and ``steer_command`` ``driver_preview``)."""
    return (BODY_OUTPUTS + LATERAL_OUTPUTS
            + tuple(f"{q}_{c}" for q in CORNER_OUTPUTS + ("fy",) for c in CORNERS))


BODY_OUTPUTS = ("heave", "pitch", "roll", "heave_acceleration", "pitch_acceleration",
                "roll_acceleration", "seat_acceleration")
LATERAL_OUTPUTS = ("sway", "yaw", "steer", "steer_command")
CORNER_OUTPUTS = ("travel", "fz", "zw")


def _lateral_row(model: "RideModel", name: str, ns: int, speed: float) -> np.ndarray:
    """C row (ns,) of a lateral output: ``sway`` y and ``yaw`` psi (coordinates 7, 8),
    ``steer`` the front road-wheel angle (:meth:`RideModel.steer_row`), ``steer_command``
    the driver's command (:meth:`RideModel.steer_command_row`), ``fy_c`` the lateral tyre
    force (:meth:`RideModel.lateral_force_rows`)."""
    steers = model.driver_preview is not None
    need = {"sway": model.lateral, "yaw": model.yaw, "steer": steers,
            "steer_command": steers}.get(name, model.lateral)
    if not need:
        raise ValueError(f"ride output {name!r} needs the model option that has it "
                         "(sway, fy_c: lateral; yaw: yaw; steer, steer_command: "
                         "driver_preview)")
    if name in ("sway", "yaw"):
        row = np.zeros(ns)
        row[7 if name == "sway" else 8] = 1.0
        return row
    if name == "steer":
        return model.steer_row(speed, ns)
    if name == "steer_command":
        return model.steer_command_row(speed, ns)
    return model.lateral_force_rows(speed, ns)[CORNERS.index(name.rpartition("_")[2])]


def _output_rows(model: "RideModel", outputs, A, B, seat,
                 speed: float = 0.0) -> tuple[np.ndarray, list]:
    """(C, D) of y = C X + D(jw) u_wheel for each output: C (n_out, ns); D a list of
    (d0, d1) pairs (4,) with D = d0 + jw d1 (the direct road terms of the tyre load)."""
    n, nq = model.n, model.nq
    ns = A.shape[0]
    C = np.zeros((len(outputs), ns))
    D = []
    seat_r = seat.body_offset(model.params) if seat is not None else None
    for o, name in enumerate(outputs):
        d0 = np.zeros(4)
        d1 = np.zeros(4)
        base, _, corner = name.rpartition("_")
        if name in ("heave", "pitch", "roll"):
            C[o, ("heave", "pitch", "roll").index(name)] = 1.0
        elif name in LATERAL_OUTPUTS or (base == "fy" and corner in CORNERS):
            C[o] = _lateral_row(model, name, ns, speed)
            if base == "fy":
                d0 = model.camber_road_terms()[CORNERS.index(corner)].copy()
        elif base == "fy_slip" and corner in CORNERS:
            _lateral_row(model, "fy_" + corner, ns, speed)          # the option check
            C[o] = model.slip_force_rows(speed, ns)[CORNERS.index(corner)]
        elif name.endswith("_acceleration"):
            if name == "seat_acceleration":
                if seat_r is None:
                    raise ValueError("seat_acceleration needs a seat point")
                s = np.zeros(n)
                s[:3] = [1.0, -seat_r[0], seat_r[1]]   # z - x theta + y phi (vertical)
            else:
                s = np.zeros(n)
                s[("heave", "pitch", "roll").index(name[:-len("_acceleration")])] = 1.0
            C[o] = s @ A[nq:nq + n]
            D.append(("acc", s))
            continue
        elif corner in CORNERS and base in CORNER_OUTPUTS:
            i = CORNERS.index(corner)
            if base == "travel":
                C[o, :n] = model.S[i]
            elif base == "zw":
                C[o, 3 + i] = 1.0
            else:  # dynamic tyre load kt (zr - zw) + ct (zr' - zw')
                C[o, 3 + i] = -model.kt
                C[o, nq + 3 + i] = -model.ct
                d0[i] = model.kt
                d1[i] = model.ct
        else:
            raise ValueError(f"ride output {name!r}: valid are {', '.join(output_names())}")
        D.append((d0, d1))
    return C, D


def _wheel_input_matrix(model: "RideModel", B: np.ndarray, w: float) -> np.ndarray:
    """B_w (ns, 4): the state input of unit road heights under each wheel at frequency w
    (zr, its rate j w zr and, for the paper bar law, rb = zr_l - zr_r linearised)."""
    rb = np.zeros((2, 4))
    rb[0, 0], rb[0, 1], rb[1, 2], rb[1, 3] = 1.0, -1.0, 1.0, -1.0
    return B[:, :4] + 1j * w * B[:, 4:8] + B[:, 8:10] @ rb


def wheel_frequency_response(model: "RideModel", f, outputs, speed: float = 0.0,
                             seat=None) -> np.ndarray:
    """H (n_out, 4, n_f): each output per unit road height under each wheel (the others
    flat), at frequencies ``f`` [Hz]; complex, SI units per metre. ``seat``: a
    vehicle.comfort.SeatPoint for ``seat_acceleration`` (default: the driver's)."""
    from vehicle.comfort import SeatPoint

    f = np.atleast_1d(np.asarray(f, dtype=float))
    outputs = list(outputs)
    A, B = model.state_space(speed)
    C, D = _output_rows(model, outputs, A, B, seat or SeatPoint(), speed)
    ns = A.shape[0]
    n, nq = model.n, model.nq
    eye = np.eye(ns)
    H = np.empty((len(outputs), 4, f.size), dtype=complex)
    for j, fj in enumerate(f):
        w = 2 * math.pi * fj
        Bw = _wheel_input_matrix(model, B, w)
        X = np.linalg.solve(1j * w * eye - A, Bw)
        Y = C @ X
        for o, d in enumerate(D):
            if isinstance(d[0], str):          # acceleration: s . (A X + B_w)[velocity rows]
                Y[o] += d[1] @ Bw[nq:nq + n]
            else:
                Y[o] += d[0] + 1j * w * d[1]
        H[:, :, j] = Y
    return H


def track_frequency_response(model: "RideModel", f, outputs, speed: float, roughness,
                             seat=None) -> np.ndarray:
    """H (n_out, 2, n_f) per unit height of the (left, right) track of ``roughness``
    (vehicle.roughness) at the front axle: wheel i reads w_L(y_i) z_L + w_R(y_i) z_R (the
    road's lateral weights) ``(a - x_i) / speed`` seconds after the front axle."""
    if not speed > 0:
        raise ValueError("a road input needs speed > 0")
    f = np.atleast_1d(np.asarray(f, dtype=float))
    Hw = wheel_frequency_response(model, f, outputs, speed, seat)
    wl, wr = roughness.lateral_weights(model.y)
    delay = (model.params.a - model.x) / speed
    phase = np.exp(-2j * math.pi * np.outer(delay, f))          # (4, n_f)
    return np.stack([np.einsum("owf,wf,w->of", Hw, phase, wl),
                     np.einsum("owf,wf,w->of", Hw, phase, wr)], axis=1)


def road_case_weights(coherence: str, right_scale: float = 1.0) -> np.ndarray:
    """(w_L, w_R): the tracks of a one-input road per unit left track: in_phase (1, s),
    anti_phase (1, -s), a smooth right track (1, 0)."""
    if right_scale == 0.0:
        return np.array([1.0, 0.0])
    if coherence == "in_phase":
        return np.array([1.0, right_scale])
    if coherence == "anti_phase":
        return np.array([1.0, -right_scale])
    raise ValueError(f"coherence {coherence!r}: a one-input road is in_phase, anti_phase or "
                     "has a smooth right track")


def road_frequency_response(model: "RideModel", f, outputs, speed: float, roughness,
                            seat=None, reference: str = "fl") -> np.ndarray:
    """H (n_out, n_f) of a one-input road (in-phase, anti-phase or a smooth right track:
    :func:`road_case_weights`) per unit road height under wheel ``reference`` (what a
    measurement takes as its input)."""
    Ht = track_frequency_response(model, f, outputs, speed, roughness, seat)
    wt = road_case_weights(roughness.coherence, roughness.right_scale)
    i = CORNERS.index(reference)
    wl, wr = roughness.lateral_weights(model.y[i])
    tau = (model.params.a - model.x[i]) / speed
    ref = (wl * wt[0] + wr * wt[1]) * np.exp(-2j * math.pi * np.atleast_1d(f) * tau)
    return np.einsum("otf,t->of", Ht, wt) / ref


def response_psd(model: "RideModel", f, outputs, speed: float, roughness,
                 seat=None) -> np.ndarray:
    """One-sided PSD (n_out, n_f) [unit^2/Hz] of the outputs over ``roughness`` at
    ``speed``: H S H^H with S the tracks' spectral matrix in time, S(f) = S_n(f / V) / V."""
    f = np.atleast_1d(np.asarray(f, dtype=float))
    Ht = track_frequency_response(model, f, outputs, speed, roughness, seat)
    S = roughness.track_spectra(f / speed) / speed                # (n_f, 2, 2)
    return np.real(np.einsum("oaf,fab,obf->of", Ht, S, np.conj(Ht)))


def rms_over_road(model: "RideModel", outputs, speed: float, roughness, seat=None,
                  weighting: dict | None = None, points_per_decade: int = 400) -> dict:
    """Closed-form RMS of each output over ``roughness`` at ``speed``: sqrt of the integral
    of :func:`response_psd` over the road's band f = V [n_min, n_max] (log-spaced
    trapezoids, ``points_per_decade``); ``weighting`` maps an output to a frequency
    weighting of vehicle.comfort ("Wk", "Wd") applied as |W(f)|^2."""
    from vehicle import comfort

    lo, hi = speed * roughness.n_min, speed * roughness.n_max
    nf = int(points_per_decade * math.log10(hi / lo)) + 2
    f = np.logspace(math.log10(lo), math.log10(hi), nf)
    psd = response_psd(model, f, outputs, speed, roughness, seat)
    out = {}
    for o, name in enumerate(outputs):
        g = psd[o]
        if weighting and name in weighting:
            g = g * np.abs(comfort.response(f, weighting[name])) ** 2
        out[name] = float(math.sqrt(max(float(np.trapezoid(g, f)), 0.0)))
    return out


def camber_gains(tyre, fz: float, side: int = 1, d_gamma: float = 1e-3) -> tuple[float, float]:
    """(dFy/dgamma [N/rad], dMz/dgamma [N m/rad]) of ``tyre`` at load ``fz``, zero slip:
    the camber thrust and moment in the kernel's convention (gamma = asin(a . n), ISO-W
    forces), by central difference over +-``d_gamma``."""
    f = [np.atleast_2d(tyre.forces(fz, 0.0, 0.0, g, 20.0, 1.0, side))[0]
         for g in (d_gamma, -d_gamma)]
    return (float(f[0][1] - f[1][1]) / (2 * d_gamma), float(f[0][2] - f[1][2]) / (2 * d_gamma))


def equivalent_lateral_gains(tyre, fz: float, slip_rms: float, side: int = 1,
                             nodes: int = 40) -> tuple[float, float]:
    """(C_eq [N/rad], trail_eq [m]): the Gaussian statistical linearisation of the tyre's
    lateral force and aligning moment at load ``fz`` for a zero-mean Gaussian tan(slip
    angle) of r.m.s. ``slip_rms`` (no longitudinal slip, no camber): C_eq =
    -E[s Fy(s)] / E[s^2] and trail_eq = E[s Mz(s)] / E[s^2] / C_eq, s = tan(alpha), the
    gains that minimise the mean-square error of the linear law (Gauss-Hermite quadrature
    with ``nodes`` points over the tyre's own ``forces``)."""
    x, w = np.polynomial.hermite_e.hermegauss(nodes)
    w = w / w.sum()
    ts = slip_rms * x
    n = x.size
    f = np.atleast_2d(tyre.forces(np.full(n, fz), np.zeros(n), np.arctan(ts), np.zeros(n),
                                  np.full(n, 20.0), 1.0, side))
    var = float(np.sum(w * ts * ts))
    c_eq = -float(np.sum(w * ts * f[:, 1])) / var
    if not c_eq > 0:
        raise ValueError(f"equivalent_lateral_gains: the tyre gives no cornering stiffness "
                         f"at slip r.m.s. {slip_rms} and load {fz} N")
    return c_eq, float(np.sum(w * ts * f[:, 2])) / var / c_eq


def steering_servo_dynamics(params: VehicleParams) -> tuple[float, float]:
    """(omega [rad/s], zeta) of the MuJoCo car's steering at a front road wheel: the steer
    hinge held to its command by the steer servo of vehicle.build (force kp (delta_cmd -
    delta) - kv delta', kp = ``steering.stiffness``, kv = ``steering.damping``) against the
    steered corner's inertia J about the hinge (:func:`steered_inertia`):
    J delta'' = kp (delta_cmd - delta) - kv delta', i.e. omega^2 = kp / J and
    2 zeta omega = kv / J. The aligning moment's yield (Mz / kp, 0.1 mrad under 60 N m)
    is left out. For the sedan zeta = 3.6: two real poles, kp / kv = 111 rad/s and
    kv / J; at low frequency a lag of kv / kp = 9 ms."""
    kp, kv = float(params["steering.stiffness"]), float(params["steering.damping"])
    J = steered_inertia(params)
    if not (kp > 0 and kv >= 0 and J > 0):
        raise ValueError(f"steering.stiffness = {kp}, steering.damping = {kv}: the steering "
                         "lag needs stiffness > 0 and damping >= 0")
    omega = math.sqrt(kp / J)
    return omega, kv / J / (2.0 * omega)


def steered_inertia(params: VehicleParams) -> float:
    """Inertia [kg m^2] of a front corner about its steer hinge in the MuJoCo car
    (vehicle.build's equivalent corner): the steer joint's armature (mjcf/car.xml, class
    "steer"), the upright's own inertia and the wheel's transverse inertia (both bodies
    centred on the hinge axis)."""
    from vehicle.derived import UPRIGHT_INERTIA, WHEEL_TRANSVERSE_INERTIA

    return (_steer_armature() + UPRIGHT_INERTIA
            + WHEEL_TRANSVERSE_INERTIA * params.front.wheel_spin_inertia)


@functools.lru_cache(maxsize=1)
def _steer_armature() -> float:
    """The steer joint's armature [kg m^2] of mjcf/car.xml's "steer" class."""
    import xml.etree.ElementTree as ET

    from vehicle import paths

    root = ET.parse(paths.mjcf_dir() / "car.xml").getroot()
    for d in root.iter("default"):
        if d.get("class") == "steer":
            joint = d.find("joint")
            return float(joint.get("armature", 0.0)) if joint is not None else 0.0
    raise ValueError("mjcf/car.xml has no default class 'steer' (the steer hinge's)")


def _upright_inertia() -> tuple[float, float]:
    """(Ixx, Iyy) of one upright as the MuJoCo car's builder sets them (vehicle.build)."""
    from vehicle.derived import UPRIGHT_INERTIA

    return UPRIGHT_INERTIA, UPRIGHT_INERTIA


def nrmse(reference, other) -> float:
    """RMS of (other - reference) over the peak |reference| (normalised RMS error)."""
    reference = np.asarray(reference, dtype=float)
    return float(np.sqrt(np.mean((np.asarray(other) - reference) ** 2))
                 / np.max(np.abs(reference)))


__all__ = ["RideModel", "Mode", "DOFS", "MODE_LABELS", "INPUTS", "BAR_LAWS",
           "bar_wheel_forces", "bar_roll_moment_relative", "bar_roll_moment_paper",
           "road_roll_angle", "nrmse"]

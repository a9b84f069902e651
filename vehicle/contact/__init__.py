"""The tyre contact pipeline: one compiled call per MuJoCo step for every wheel of every car.

Signs and frames: vehicle.conventions (ISO-W per wheel; kappa > 0 driving; Fy ~ -C alpha).

What happens per wheel and step (``_wheel_kinematics`` and ``_apply``):

1. Road: height and normal under the wheel centre from the road's heightfield patches (the
   heights are read from the compiled MjModel's ``hfield_data``), bilinear between nodes, on
   top of the base plane (grade).
2. Geometry: spin axis ``a`` (upright y axis), ``u`` the projection of the road normal ``n``
   on the wheel plane; centre-to-road distance ``dist``; radial deflection
   ``delta = R0 |u| - dist``; contact point ``P = c - (dist/|u|) u_hat`` (ISO-W origin);
   camber ``gamma = asin(a . n)``; ``x_W = a x n / |a x n|``, ``y_W = n x x_W``.
   With ``tyre.contact_points = N > 1`` the enveloping contact (``enveloping_contact``: N
   radial springs on the lower arc, each shortened to where its ray first meets the road)
   gives the deflection, the force direction n and P instead. Where each contact model is
   valid (obstacle height and length against R and the patch): vehicle.enveloping.
3. Normal load: ``Fz = kz delta + cz d(delta)/dt`` for delta > 0, clipped at 0 (never pulls;
   the wheel may leave the road).
4. Velocities from the upright's spatial velocity (MuJoCo ``cvel``): ``V_x, V_y`` of the
   contact point in ISO-W, the wheel's absolute spin ``Omega`` (joint rate + upright rate
   about ``a``), slip velocity ``V_sx = V_x - Omega R_e`` with ``R_e = R0 - delta / 3``.
5. Slips. Transient (default, and the low-speed formulation): two deflection states per
   wheel, ``u_x, u_y`` [m], kept as MuJoCo actuator activations (integrator dynamics whose
   ctrl this kernel writes, so they are part of the MuJoCo state):
       du_x/dt = -V_sx - |V_x| u_x / sigma_kappa,   kappa' = u_x / sigma_kappa
       du_y/dt =  V_y  - |V_x| u_y / sigma_alpha,   alpha' = atan(u_y / sigma_alpha)
   (Pacejka, Tire and Vehicle Dynamics, sec. 7.2). At speed they converge to the steady
   slips with time constant sigma/|V_x|; at standstill they become springs of stiffness
   C/sigma, so a braked car holds on a slope without creeping. |kappa'| and |tan alpha'| are
   bounded by 1.5 at speed; towards standstill the bound shrinks (linearly in |V_x| below
   ``low_speed``) to the deflection at which the linear carcass spring reaches the peak
   friction force, mu_peak Fz / C (a sliding patch cannot store more), so a wheel that
   locked while braking does not push the stopped car back with a stored slip of -1; a
   state outside its bound is pulled back with a 10 ms time constant. The carcass is damped
   (Kelvin-Voigt): damping forces ``c_x u_x'`` on Fx and ``-c_y u_y'`` on Fy (each with its
   spring's sign), with c set for a damping ratio ``tyre.carcass_damping_ratio`` of the
   deflection spring C/sigma against the wheel's spin inertia (longitudinal) and the
   corner's share of the car mass (lateral). Without it the wheel-spin / deflection mode
   (about 20 Hz) is undamped by anything but |V_x|/sigma, and MuJoCo's explicit update of
   the states makes it grow below |V_x| = R^2 C dt / I (5.5 m/s for the sedan at 1 ms); a
   ratio of 0.3 keeps it damped at any speed for timesteps up to about 4 ms. Below
   ``low_speed`` a damping force ``-c_low w(|V_x|) V_s`` with
   w = (1 + cos(pi |V_x| / low_speed)) / 2 is added so that the standstill springs do not
   ring. Steady (``transient = false``): kappa = -V_sx / max(|V_x|, low_speed),
   tan alpha = V_y / max(|V_x|, low_speed) (plus the low-speed damping); usable at speed only.
6. The damping forces enter the tyre as slip (next section): the tyre model, evaluated at
   the effective slips, gives Fx, Fy, Mz, My in ISO-W -- the transmitted force; F and the
   moments are applied to the wheel body at P through ``xfrc_applied`` (which this pipeline
   owns for wheel bodies). The recorded ``kappa`` and ``alpha`` are the effective slips, so
   a wheel's recorded forces are exactly its tyre model's steady forces at its recorded
   load, slips and camber.

Friction bound
--------------
A patch cannot transmit more than friction allows, damping included. Each damping force D
(carcass and low-speed) is turned into slip through the linear stiffnesses C_kappa, C_alpha
of the tyre at the corner's static load: kappa_e = kappa' + D_x / C_kappa,
tan alpha_e = tan alpha' - D_y / C_alpha, and the tyre model gives the force at
(Fz, kappa_e, alpha_e, gamma, mu). In the linear range this is exactly F' + D (the
Kelvin-Voigt carcass); towards the limit the damping's share shrinks with the slope of the
force curve and vanishes where the patch slides, so |F| never leaves the model's own
friction envelope B(Fz, gamma, mu) = max over (kappa, alpha) of |F|. A sliding patch stores
no more deflection: at speed the state is a slip memory (|kappa'|, |tan alpha'| <= 1.5), and
below ``low_speed`` its bound shrinks to the friction deflection mu_peak Fz / C (item 5).
Per tyre model:
* linear: none. The linear tyre has no friction limit and ignores the road's mu (it is the
  linear range's closed-form tyre); its damping stays linear, F = C kappa' + D.
* Fiala: the friction circle of radius mu mu_s Fz, mu_s = UMAX - (UMAX - UMIN) SSa, so
  B = mu UMAX Fz (free rolling) and mu UMIN Fz in a full slide (kappa = -1: a locked wheel
  slides at Fx = mu UMIN Fz - (mu UMIN Fz)^2 / (4 CSLIP)); camber does not enter.
* Magic Formula: the model's own combined-slip envelope at that load, camber and mu (with
  LMUX, LMUY, the camber and pressure terms and the slip-speed decay). It is not the ellipse
  of the pure-slip peaks Dx, Dy: the combined-slip weighting functions of sedan.tir reach
  1.09 times that ellipse at mu = 1 and 1.3 times at mu = 0.3 (their slip scales are not
  scaled by mu), and the pipeline keeps what the data give.
* a user's Python tyre: its own ``forces()`` at the effective slips, hence its own envelope;
  C_kappa, C_alpha are its slip and cornering stiffness at the static load
  (``Tyre.slip_stiffness``, ``Tyre.cornering_stiffness``).

Plausibility
------------
Every step the kernel checks the state against bounds no car reaches (``_check_wheel``,
``_check_joints``): a tyre deflection beyond the unloaded radius (the wheel centre at the
road), a suspension travel beyond its stops by more than a stop yields under the largest load
a tyre can carry (kz R0, ``Simulation.install_travel_limits``), a body speed above
``SPEED_LIMIT`` (540 km/h), a body rotation above ``BODY_RATE_LIMIT``, a wheel spinning
faster than energy allows (1/2 I Omega^2 at most what the car's motion at SPEED_LIMIT and the
drive's max_power since t = 0 can have given it: a lifted driven wheel may spin up, a
diverging one outruns that), any other joint's rate above ``QVEL_LIMIT``, a non-finite tyre
force (NaN fails every comparison, so a NaN anywhere is caught). The first violation is
recorded in the diagnostic block (time, quantity, wheel or joint, value, limit:
``TyrePipeline.diag``); vehicle.simulate raises SimulationDiverged with it before MuJoCo's
own reset (at 1e10).

Per car, from its command row in MjData.userdata (linear in time between two samples set by
the driver; ``_car_commands``, ``_actuate``): road-wheel steer (Ackermann split onto the two
front wheels, each through its corner's polynomial steer map into its steer actuator's
ctrl: an equivalent corner's steer-hinge servo, a linkage corner's tie-rod actuator;
WheelBinding), drive torque (split by the drive layout, limited by max torque and power) on
the wheel motors, brake torque on each wheel's brake damper (dry friction above a hold
speed, a stiff viscous hold below, so a braked wheel holds still). Every command reaches
MuJoCo through MjData (ctrl, userdata); the kernel writes nothing into the MjModel, so one
MjModel serves any number of MjData (threads, ``mujoco.rollout``; TyrePipeline.for_data).

Speed: every array is packed into five arguments (views on MjData memory, one int table,
one float table, an unused placeholder) because each array argument costs numba ~0.2 us to
unbox.
"""
from __future__ import annotations

from vehicle.contact.layout import *  # noqa: F401,F403
from vehicle.contact.road_lookup import enveloping_contact, radial_spring_rate, road_height
from vehicle.tyres.dispatch import (TYRE_FIALA, TYRE_LINEAR, TYRE_MF, TYRE_PYTHON, tyre_constants,
                                    tyre_forces_batch, tyre_model_id)
from vehicle.contact.commands import _actuate, _brakes, _car_commands
from vehicle.contact.wheel import (_apply, _wheel_kinematics, carcass_damping,
                                   low_speed_damping_for)
from vehicle.contact.checks import _check_forces, _check_joints, _check_wheel
from vehicle.contact.kernel import _car_outputs, step_kernel
from vehicle.contact.tables import TyrePipeline, WheelBinding, _span_view
from vehicle.contact.callback import (NRG, REG_SLOTS, REGISTRY, RG_DATA, compiled_callback,
                                      registry_row)

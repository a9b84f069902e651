"""A tyre test rig in MuJoCo: one wheel, driven through the very callback path of the car.

The rig (built with MjSpec from the car's classes, mjcf/car.xml, as the car's corners):

    world -> carriage (slide along x, huge mass: imposed forward speed V)
          -> fixture  (yawed by -alpha and rolled by gamma, so the wheel runs at slip angle
                       alpha and inclination gamma in ISO-W, vehicle.conventions)
          -> upright  (vertical slide; its weight sets the vertical load Fz)
          -> wheel    (spin hinge with a huge inertia: imposed spin for slip ratio kappa)

After the relaxation transients, the force the contact pipeline applies to the wheel, seen
in the imposed wheel frame, is compared with the tyre model's own curve at the imposed
(Fz, kappa, alpha, gamma). That checks the whole per-step path: road look-up, contact
geometry, contact-point velocity, slips, ISO-W axes and the application of the force.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from vehicle import callbacks, names
from vehicle.build import add_wheel_visual, scene_spec
from vehicle.contact import (NCM, O_FX, O_FY, O_FZ, O_MZ, O_ALPHA, O_KAPPA, O_GAMMA,
                             TyrePipeline, WheelBinding)
from vehicle.conventions import GRAVITY
from vehicle.derived import UPRIGHT_INERTIA
from vehicle.road import Road
from vehicle.formulas import effective_rolling_radius
from vehicle.contact.car_constants import CarConstants

CARRIAGE_MASS = 1.0e9     # kg: the tyre cannot change the imposed speed
SPIN_INERTIA = 1.0e8      # kg m^2: nor the imposed spin


@dataclass
class RigPoint:
    """One rig measurement: imposed inputs and the forces measured in ISO-W."""

    fz: float
    kappa: float
    alpha: float
    gamma: float
    fx: float
    fy: float
    mz: float
    fz_measured: float
    kappa_measured: float
    alpha_measured: float
    gamma_measured: float


def _rig_model(tyre, alpha: float, gamma: float, fz: float) -> mujoco.MjSpec:
    scene = scene_spec(visual=True)
    scene.nuserdata = NCM             # the pipeline's command row (vehicle.contact)
    cls = scene.find_default
    carriage = scene.worldbody.add_body(name="carriage", explicitinertial=True,
                                        mass=CARRIAGE_MASS, ipos=[0, 0, 0], inertia=[1, 1, 1])
    carriage.add_joint(name="travel", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[1, 0, 0])
    # orientation: yaw -alpha (velocity then makes angle alpha with the wheel, ISO sign),
    # then roll gamma about the wheel's x axis (top of the wheel to the right for gamma > 0)
    ca, sa = math.cos(-alpha / 2), math.sin(-alpha / 2)
    cg, sg = math.cos(gamma / 2), math.sin(gamma / 2)
    w1, x1, y1, z1 = ca, 0.0, 0.0, sa
    w2, x2, y2, z2 = cg, sg, 0.0, 0.0
    quat = [w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2]
    fixture = carriage.add_body(name="fixture", quat=quat)
    # the load slide stays vertical in the world whatever the camber: its axis in the
    # fixture frame is R^T e_z
    qw, qx, qy, qz = quat
    rot = np.array([[1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw)],
                    [2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw)],
                    [2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy)]])
    defl = fz / tyre.vertical_stiffness
    carriage.pos = [0, 0, tyre.unloaded_radius - defl]
    # the corner of the car (vehicle.build: an upright on its suspension slide carrying the
    # wheel on its spin hinge), with the load as the upright's mass, hanging on a free
    # vertical slide damped near critically against the tyre's radial stiffness so that the
    # wheel-hop transient is gone before the measurement, and a huge spin inertia
    wheel_mass = 1.0
    upright = fixture.add_body(name=names.full("wheel", names.UPRIGHT), explicitinertial=True,
                               mass=fz / GRAVITY - wheel_mass, ipos=[0, 0, 0],
                               inertia=[UPRIGHT_INERTIA] * 3)
    upright.add_joint(cls("suspension"), name=names.full("wheel", names.SUSPENSION_JOINT),
                      axis=list(rot.T @ np.array([0.0, 0.0, 1.0])), stiffness=0,
                      damping=1.4 * math.sqrt(tyre.vertical_stiffness * fz / GRAVITY),
                      range=[-0.5, 0.5])
    wheel = upright.add_body(name=names.full("wheel", names.WHEEL), explicitinertial=True,
                             mass=wheel_mass, ipos=[0, 0, 0],
                             inertia=[SPIN_INERTIA / 2, SPIN_INERTIA, SPIN_INERTIA / 2])
    spin = names.full("wheel", names.SPIN_JOINT)
    wheel.add_joint(cls("spin"), name=spin)
    add_wheel_visual(scene, wheel, "wheel", tyre.unloaded_radius, 0.2)
    trn = mujoco.mjtTrn.mjTRN_JOINT
    for axis in ("x", "y"):
        scene.add_actuator(cls("tyre_state"), name=f"relax_{axis}", target=spin, trntype=trn)
    return scene


class TyreRig:
    """One wheel on the rig for a given tyre, load, slip angle and camber."""

    def __init__(self, tyre, fz: float, alpha: float = 0.0, gamma: float = 0.0,
                 transient: bool = True, timestep: float = 0.001):
        self.tyre, self.fz, self.alpha, self.gamma = tyre, fz, alpha, gamma
        spec = _rig_model(tyre, alpha, gamma, fz)
        spec.option.timestep = timestep
        m = spec.compile()
        d = mujoco.MjData(m)
        self.model, self.data = m, d

        def find(kind, n):
            i = mujoco.mj_name2id(m, kind, n)
            if i < 0:
                raise KeyError(f"tyre rig: no {kind.name} {n!r}")
            return i

        def bid(n):
            return find(mujoco.mjtObj.mjOBJ_BODY, n)

        def aid(n):
            return find(mujoco.mjtObj.mjOBJ_ACTUATOR, n)

        jspin = find(mujoco.mjtObj.mjOBJ_JOINT, names.full("wheel", names.SPIN_JOINT))
        up = bid(names.full("wheel", names.UPRIGHT))
        self.spin_dof = int(m.jnt_dofadr[jspin])
        self.travel_dof = int(m.jnt_dofadr[find(mujoco.mjtObj.mjOBJ_JOINT, "travel")])
        wb = WheelBinding(car=0, corner="fl", side=1, axle=0, upright=up,
                          wheel=bid(names.full("wheel", names.WHEEL)), root=int(m.body_rootid[up]),
                          spin_dof=self.spin_dof,
                          act_adr=int(m.actuator_actadr[aid("relax_x")]), ctrl_x=aid("relax_x"),
                          ctrl_y=aid("relax_y"))
        car = CarConstants(wheelbase=1.0, track_front=1.0, ackermann=0.0, max_torque=0.0,
                           max_power=1.0, max_steer=0.0, drive_split=(0.0, 0.0),
                           brake_split=(0.0, 0.0), static_corner_load=(fz, fz),
                           low_speed=0.5, low_speed_damping=0.0, transient=transient)
        self.pipeline = TyrePipeline(m, d, [wb], [car], [tyre], Road(), [])

    def measure(self, kappa: float, speed: float = 10.0, settle: float = 0.6) -> RigPoint:
        """Run at ``speed`` with slip ratio ``kappa`` imposed; forces in the imposed frame."""
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        # velocity of the carriage along world x; the wheel frame is yawed by -alpha
        d.qvel[self.travel_dof] = speed
        r_e = effective_rolling_radius(self.tyre.unloaded_radius,
                                       self.fz / self.tyre.vertical_stiffness)
        vx_wheel = speed * math.cos(self.alpha)
        d.qvel[self.spin_dof] = vx_wheel * (1.0 + kappa) / r_e
        mujoco.mj_forward(m, d)
        n = int(round(settle / m.opt.timestep))
        with callbacks.installed(d, self.pipeline):
            mujoco.mj_step(m, d, nstep=n)
            mujoco.mj_step1(m, d)
        out = self.pipeline.out[0]
        return RigPoint(self.fz, kappa, self.alpha, self.gamma, float(out[O_FX]),
                        float(out[O_FY]), float(out[O_MZ]), float(out[O_FZ]),
                        float(out[O_KAPPA]), float(out[O_ALPHA]), float(out[O_GAMMA]))

    def applied_force_in_wheel_frame(self) -> np.ndarray:
        """The force the pipeline put on the wheel body, in the imposed ISO-W axes (x, y, z)."""
        d, m = self.data, self.model
        wheel = self.pipeline.wheels[0].wheel
        f = d.xfrc_applied[wheel, :3]
        ca, sa = math.cos(-self.alpha), math.sin(-self.alpha)
        # ISO-W axes of the imposed geometry: x_W along the wheel heading (yaw -alpha),
        # y_W horizontal to its left, z_W up (flat road)
        xw = np.array([ca, sa, 0.0])
        yw = np.array([-sa, ca, 0.0])
        return np.array([f @ xw, f @ yw, f[2]])


def sweep(tyre, fz: float, kappas=(0.0,), alphas=(0.0,), gamma: float = 0.0,
          speed: float = 10.0) -> list[RigPoint]:
    """Rig points over slip ratios at each slip angle (one rig model per slip angle)."""
    pts = []
    for a in alphas:
        rig = TyreRig(tyre, fz, alpha=a, gamma=gamma)
        for k in kappas:
            pts.append(rig.measure(k, speed))
    return pts

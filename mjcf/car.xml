<!-- The car's element classes: every fixed (non-vehicle) choice of the MJCF a car is made of.
     mjcf/scene.xml includes this file; vehicle/build.py creates the car's bodies, joints,
     tendons and actuators in code (mujoco.MjSpec) with these classes and fills in every
     number from the vehicle TOML file (nothing numeric here is a vehicle parameter).
     Names: vehicle/names.py. Axes and signs: vehicle/conventions.py.

     Physics model (what mj_step sees): a chassis on a free joint; per corner an upright on
     its suspension slide (and steer hinge in front) carrying a wheel on its spin hinge; the
     anti-roll bars as fixed tendons; per wheel a brake damper and two tyre states (the
     drive torque goes to MjData.qfrc_applied); per steered wheel a steer servo. No geoms,
     sites or frame bodies: the drawn car (classes body_visual, wheel_visual) is the
     visual variant of the same build, same qpos / qvel layout (vehicle.build,
     visual=True), used by render/ to replay states. -->
<mujoco model="car">
  <compiler angle="radian" autolimits="true"/>
  <default>
    <default class="suspension">
      <!-- positive = bump; bump stops are the joint range (limit rows only when hit) -->
      <joint type="slide" axis="0 0 1" armature="0" frictionloss="0"/>
    </default>
    <default class="steer">
      <!-- positive = left (ISO); armature: the steering system's share at the wheel -->
      <joint type="hinge" axis="0 0 1" armature="0.05"/>
    </default>
    <default class="spin">
      <!-- positive = rolling forward; the brake is an actuator (class brake), not friction -->
      <joint type="hinge" axis="0 1 0" damping="0" armature="0" frictionloss="0"/>
    </default>
    <default class="body_twist">
      <joint type="hinge" axis="1 0 0"/>
    </default>
    <default class="anti_roll_bar">
      <tendon stiffness="0" damping="0" springlength="0"/>
    </default>
    <!-- the steering system: a position servo per steered wheel, force
         kp (ctrl - q) - kv dq/dt (+ kp q0 on a tie rod), ctrl = the kernel's steer target;
         its damping is implicit under implicitfast, so it is stable at any timestep -->
    <default class="steer_servo">
      <general dyntype="none" gaintype="fixed" biastype="affine" ctrllimited="false"/>
    </default>
    <!-- a compliant tie rod: force k * ctrl along the rod, ctrl = the commanded length
         change (the rod's own spring pulls it back to its design length) -->
    <default class="tie_rod_drive">
      <general dyntype="none" gaintype="fixed" biastype="none" ctrllimited="false"/>
    </default>
    <!-- the brake: torque -ctrl * omega (omega the spin joint's rate, the wheel against its
         upright), ctrl = T_brake / max(|omega|, omega_stick) set by the kernel: dry friction
         above omega_stick, a stiff viscous hold below; velocity-implicit under implicitfast -->
    <default class="brake">
      <general dyntype="none" gaintype="affine" gainprm="0 0 -1" biastype="none"
               ctrllimited="false"/>
    </default>
    <default class="tyre_state">
      <!-- integrator whose ctrl (the state's rate) is written by the tyre kernel; no force -->
      <general dyntype="integrator" gainprm="0" biasprm="0 0 0" ctrllimited="false"
               actlimited="false"/>
    </default>
    <!-- drawn only (the visual variant) -->
    <default class="body_visual">
      <geom type="box" contype="0" conaffinity="0" group="2" density="0"
            rgba="0.13 0.32 0.62 1"/>
      <default class="cabin">
        <geom rgba="0.7 0.8 0.9 0.6"/>
      </default>
    </default>
    <default class="wheel_visual">
      <geom contype="0" conaffinity="0" group="2" density="0"/>
      <default class="tyre">
        <geom type="cylinder" rgba="0.08 0.08 0.08 1"/>
      </default>
      <default class="rim">
        <geom type="cylinder" rgba="0.75 0.75 0.78 1"/>
      </default>
      <!-- a spoke so the spin can be seen -->
      <default class="spoke">
        <geom type="box" rgba="0.9 0.2 0.1 1"/>
      </default>
    </default>
    <!-- the optional rollover guard: a chassis box that collides with the floor plane only
         (tyres never use MuJoCo contacts; cars of a fleet never touch each other) -->
    <default class="rollover_guard">
      <geom type="box" contype="2" conaffinity="1" group="3" density="0"
            rgba="0.5 0.5 0.5 0.3"/>
    </default>
  </default>
</mujoco>

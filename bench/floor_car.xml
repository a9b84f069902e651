<!-- The reference floor car of the benchmarks (issue 14): the sedan's bodies and joints and
     nothing else. A free chassis (the sedan's sprung mass and inertia about its CG), four
     uprights on vertical suspension slides (spring and damper as the sedan's wheel rates),
     two steer hinges in front, four wheels on spin hinges, with the sedan's unsprung masses
     and inertias. No constraints (no equalities, limits or contacts), no actuators, no
     tendons, no callback: what MuJoCo's mj_step costs for this mechanism is the floor every
     bench in bench/ divides by (bench/floor.py). Numbers: vehicle/presets/sedan.toml as the
     project's builder composes it (tests/test_bench_floor.py checks that they agree). -->
<mujoco model="floor_car">
  <compiler angle="radian"/>
  <option timestep="0.001" integrator="implicitfast" gravity="0 0 -9.81">
    <flag energy="disable"/>
  </option>
  <default>
    <joint armature="0" frictionloss="0"/>
    <default class="front">
      <joint type="slide" axis="0 0 1" stiffness="24453.137879749014"
             springref="-0.106864485610156" damping="1786.2441002440723"/>
    </default>
    <default class="rear">
      <joint type="slide" axis="0 0 1" stiffness="19635.504745231297"
             springref="-0.1081530395548243" damping="1649.0833034887382"/>
    </default>
    <default class="steer">
      <joint type="hinge" axis="0 0 1" armature="0.05"/>
    </default>
    <default class="spin">
      <joint type="hinge" axis="0 1 0"/>
    </default>
  </default>
  <!-- upright: 40 % of the 31.896 kg unsprung corner, wheel the rest (vehicle/derived.py) -->
  <worldbody>
    <body name="chassis" pos="0 0 0.61373004">
      <freejoint name="free"/>
      <inertial pos="0 0 0" mass="965.7108098804363"
                diaginertia="207.26524557936952 1565.8178787125541 1513.32"/>
      <body name="fl_upright" pos="1.1561957064 0.69342 -0.2882150746" childclass="front">
        <inertial pos="0 0 0" mass="12.75843652113568" diaginertia="0.1 0.1 0.1"/>
        <joint name="fl_suspension"/>
        <joint name="fl_steer" class="steer"/>
        <body name="fl_wheel">
          <inertial pos="0 0 0" mass="19.137654781703517" diaginertia="0.85 1.7 0.85"/>
          <joint name="fl_spin" class="spin"/>
        </body>
      </body>
      <body name="fr_upright" pos="1.1561957064 -0.69342 -0.2882150746" childclass="front">
        <inertial pos="0 0 0" mass="12.75843652113568" diaginertia="0.1 0.1 0.1"/>
        <joint name="fr_suspension"/>
        <joint name="fr_steer" class="steer"/>
        <body name="fr_wheel">
          <inertial pos="0 0 0" mass="19.137654781703517" diaginertia="0.85 1.7 0.85"/>
          <joint name="fr_spin" class="spin"/>
        </body>
      </body>
      <body name="rl_upright" pos="-1.4227170936 0.68199 -0.285122525" childclass="rear">
        <inertial pos="0 0 0" mass="12.75843652113568" diaginertia="0.1 0.1 0.1"/>
        <joint name="rl_suspension"/>
        <body name="rl_wheel">
          <inertial pos="0 0 0" mass="19.137654781703517" diaginertia="0.85 1.7 0.85"/>
          <joint name="rl_spin" class="spin"/>
        </body>
      </body>
      <body name="rr_upright" pos="-1.4227170936 -0.68199 -0.285122525" childclass="rear">
        <inertial pos="0 0 0" mass="12.75843652113568" diaginertia="0.1 0.1 0.1"/>
        <joint name="rr_suspension"/>
        <body name="rr_wheel">
          <inertial pos="0 0 0" mass="19.137654781703517" diaginertia="0.85 1.7 0.85"/>
          <joint name="rr_spin" class="spin"/>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>

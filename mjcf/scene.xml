<!-- The world a car drives in: options, the car's classes (car.xml), light, sky, and the
     ground plane. vehicle/build.py adds one or more cars and the road's heightfield patches.
     The physics model keeps the options and the fine road heightfields (group 4, read by
     the tyre kernel); the light, textures, materials and the floor plane are drawn only and
     kept in the visual variant (the floor also when a car has a rollover guard).
     Visual groups: 2 drawn (car, coarse road), 3 and 4 hidden (rollover guard, the fine
     heightfield the tyres read). -->
<mujoco model="scene">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.001" integrator="implicitfast" gravity="0 0 -9.81">
    <flag energy="disable"/>
  </option>
  <include file="car.xml"/>
  <visual>
    <global offwidth="1280" offheight="720"/>
    <quality shadowsize="0"/>
    <headlight ambient="0.45 0.45 0.45" diffuse="0.5 0.5 0.5" specular="0.1 0.1 0.1"/>
    <!-- znear and zfar are fractions of the extent below: 0.1 m and 400 m -->
    <map znear="0.005" zfar="20"/>
  </visual>
  <statistic extent="20" center="0 0 0.5"/>
  <asset>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.55 0.7 0.9" rgb2="0.95 0.97 1"
             width="256" height="256"/>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.42 0.42 0.44" rgb2="0.36 0.36 0.38"
             mark="edge" markrgb="0.9 0.9 0.9" width="512" height="512"/>
    <material name="road" texture="grid" texrepeat="1 1" texuniform="true" reflectance="0"/>
    <material name="hump" rgba="0.85 0.7 0.2 1"/>
  </asset>
  <worldbody>
    <light name="sun" directional="true" pos="0 0 50" dir="-0.3 0.2 -1" castshadow="false"
           diffuse="0.6 0.6 0.6"/>
    <geom name="floor" type="plane" size="200 20 0.1" material="road" contype="1"
          conaffinity="2" group="2"/>
  </worldbody>
</mujoco>

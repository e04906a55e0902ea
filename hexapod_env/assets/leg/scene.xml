<!-- The single-leg test bench: the leg of leg.xml above a flat floor, with light and cameras. -->
<mujoco model="hexapod_leg_scene">
  <include file="leg.xml"/>

  <option timestep="0.001" integrator="implicitfast" cone="pyramidal"/>
  <statistic center="0 0 0.6" extent="1.4"/>

  <visual>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" specular="0 0 0"/>
    <rgba haze="0.15 0.25 0.35 1"/>
    <global azimuth="90" elevation="-15" offwidth="1280" offheight="720"/>
  </visual>

  <asset>
    <texture type="skybox" builtin="gradient" rgb1="0.3 0.5 0.7" rgb2="0 0 0" width="512" height="3072"/>
    <texture type="2d" name="groundplane" builtin="checker" mark="edge" rgb1="0.2 0.3 0.4"
             rgb2="0.1 0.2 0.3" markrgb="0.8 0.8 0.8" width="300" height="300"/>
    <material name="groundplane" texture="groundplane" texuniform="true" texrepeat="5 5" reflectance="0.2"/>
  </asset>

  <worldbody>
    <light pos="0 0 3" dir="0 0 -1" directional="true"/>
    <geom name="floor" size="0 0 0.05" type="plane" material="groundplane" contype="1" conaffinity="1"/>
    <!-- side view of the leg's x-z working plane, from world -y -->
    <camera name="side" pos="0.2 -2.6 0.75" xyaxes="1 0 0 0 0.2 1" fovy="45"/>
    <camera name="perspective" pos="1.6 -1.8 1.4" xyaxes="0.75 0.66 0 -0.28 0.32 0.9" fovy="45"/>
  </worldbody>

  <keyframe>
    <!-- foot on the ground below the hip: inverse_kinematics((0, 0, 1.1)), knee +1 -->
    <key name="home" qpos="0 -0.7074832118 1.1902491351"/>
  </keyframe>
</mujoco>

<!-- The hexapod of hexapod.xml on a flat floor, with light and cameras. -->
<mujoco model="hexapod_scene">
  <include file="hexapod.xml"/>

  <option timestep="0.001" integrator="implicitfast" cone="pyramidal"/>
  <statistic center="0 0 0.6" extent="2.5"/>

  <visual>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" specular="0 0 0"/>
    <rgba haze="0.15 0.25 0.35 1"/>
    <global azimuth="120" elevation="-20" offwidth="1280" offheight="720"/>
    <!-- the shadow map covers twice the model's extent: no shadow acne on the far floor -->
    <map shadowclip="2"/>
  </visual>

  <asset>
    <texture type="skybox" builtin="gradient" rgb1="0.3 0.5 0.7" rgb2="0 0 0" width="512" height="3072"/>
    <texture type="2d" name="groundplane" builtin="checker" mark="edge" rgb1="0.2 0.3 0.4"
             rgb2="0.1 0.2 0.3" markrgb="0.8 0.8 0.8" width="300" height="300"/>
    <material name="groundplane" texture="groundplane" texuniform="true" texrepeat="5 5" reflectance="0.2"/>
  </asset>

  <worldbody>
    <!-- oblique sun that follows the robot, so the body and legs cast shadows the cameras see -->
    <light name="sun" pos="-1.4 -2.0 4" dir="0.35 0.5 -1" directional="true" mode="trackcom"/>
    <geom name="floor" size="0 0 0.05" type="plane" material="groundplane" contype="1" conaffinity="1"/>
    <camera name="side" pos="0 -4.2 1.0" xyaxes="1 0 0 0 0.2 1" fovy="45" mode="trackcom"/>
    <camera name="perspective" pos="2.8 -3.0 2.2" xyaxes="0.73 0.68 0 -0.3 0.33 0.9" fovy="45" mode="trackcom"/>
  </worldbody>

  <keyframe>
    <!-- standing on all six feet, every leg at inverse_kinematics((0, 0, 1.1)) -->
    <key name="home" qpos="0 0 1.15 1 0 0 0 0 -0.7074832118 1.1902491351 0 -0.7074832118 1.1902491351 0 -0.7074832118 1.1902491351 0 -0.7074832118 1.1902491351 0 -0.7074832118 1.1902491351 0 -0.7074832118 1.1902491351"/>
  </keyframe>
</mujoco>

<!--
  The hexapod of Gal, Ciocirlan, Vladareanu (Sensors 2022, Sec. 2, Fig. 1a): three rigidly linked
  modules ("bipedal robots"), each carrying a left and a right copy of ../leg/leg.xml.
  Body numbers are ours (the paper gives none): see README.md and hexapod_env.robot.BodyParams.

  Each leg is attached through a frame rotated by pi about x, so every leg's joint-1 frame is the
  paper frame of that leg (z down, x forward). Names: <module>_<side>_<coxa|femur|tibia|foot...>,
  modules front, middle, rear; sides left (+y) and right (-y).
-->
<mujoco model="hexapod">
  <compiler angle="radian" autolimits="true"/>

  <asset>
    <model name="leg" file="../leg/leg.xml"/>
  </asset>

  <default>
    <default class="module">
      <geom type="box" contype="1" conaffinity="1" group="2" density="0" rgba="0.35 0.40 0.48 1"/>
    </default>
  </default>

  <worldbody>
    <!-- hips 1.12 m above the floor: every foot point on the ground (z_paper = 1.1 m) at home -->
    <body name="torso" pos="0 0 1.15">
      <freejoint name="root"/>
      <site name="imu" pos="0 0 0" size="0.02" group="4"/>
      <body name="front_module" pos="0.55 0 0">
        <inertial pos="0 0 0" mass="4" diaginertia="0.08453333333 0.08453333333 0.1666666667"/>
        <geom name="front_module" class="module" size="0.25 0.25 0.03"/>
        <frame pos="0 0.25 -0.03" quat="0 1 0 0">
          <attach model="leg" body="coxa" prefix="front_left_"/>
        </frame>
        <frame pos="0 -0.25 -0.03" quat="0 1 0 0">
          <attach model="leg" body="coxa" prefix="front_right_"/>
        </frame>
      </body>
      <body name="middle_module" pos="0 0 0">
        <inertial pos="0 0 0" mass="4" diaginertia="0.08453333333 0.08453333333 0.1666666667"/>
        <geom name="middle_module" class="module" size="0.25 0.25 0.03"/>
        <frame pos="0 0.25 -0.03" quat="0 1 0 0">
          <attach model="leg" body="coxa" prefix="middle_left_"/>
        </frame>
        <frame pos="0 -0.25 -0.03" quat="0 1 0 0">
          <attach model="leg" body="coxa" prefix="middle_right_"/>
        </frame>
      </body>
      <body name="rear_module" pos="-0.55 0 0">
        <inertial pos="0 0 0" mass="4" diaginertia="0.08453333333 0.08453333333 0.1666666667"/>
        <geom name="rear_module" class="module" size="0.25 0.25 0.03"/>
        <frame pos="0 0.25 -0.03" quat="0 1 0 0">
          <attach model="leg" body="coxa" prefix="rear_left_"/>
        </frame>
        <frame pos="0 -0.25 -0.03" quat="0 1 0 0">
          <attach model="leg" body="coxa" prefix="rear_right_"/>
        </frame>
      </body>
    </body>
  </worldbody>

  <sensor>
    <accelerometer name="imu_acc" site="imu"/>
    <gyro name="imu_gyro" site="imu"/>
    <framequat name="imu_quat" objtype="site" objname="imu"/>
  </sensor>
</mujoco>

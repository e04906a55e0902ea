<!--
  One 3-DOF leg of the hexapod of Gal, Ciocirlan, Vladareanu (Sensors 2022, 22(10):3663),
  on a fixed mount. See README.md in this folder for where every number comes from.

  Frames: the body `mount` is rotated by pi about world x, so its frame *is* the paper frame
  (origin at joint 1, z down, x forward): p_paper = diag(1, -1, -1) (p_world - mount_pos).
  Joint angles are the paper's angles, without offset or sign change.
-->
<mujoco model="hexapod_leg">
  <compiler angle="radian" autolimits="true"/>

  <default>
    <default class="leg">
      <joint type="hinge" damping="0" armature="0" frictionloss="0"/>
      <geom contype="0" conaffinity="0" group="2" rgba="0.72 0.74 0.78 1" density="0"/>
      <motor ctrllimited="true"/>
      <default class="coxa">
        <joint axis="0 0 1" range="-1.5708 1.5708"/>
        <motor ctrlrange="-60 60"/>
      </default>
      <default class="femur">
        <joint axis="0 1 0" range="-2.0944 2.0944"/>
        <motor ctrlrange="-150 150"/>
      </default>
      <default class="tibia">
        <joint axis="0 1 0" range="-0.35 2.8"/>
        <motor ctrlrange="-150 150"/>
      </default>
      <default class="visual">
        <geom type="box" contype="0" conaffinity="0" group="2"/>
      </default>
      <default class="foot">
        <geom type="sphere" size="0.02" contype="1" conaffinity="1" group="3" condim="3"
              priority="1" friction="1 0.005 0.0001" solref="-5000 -141" solimp="0.95 0.95 0.001 0.5 2"
              rgba="0.15 0.15 0.15 1"/>
        <site type="sphere" size="0.026" group="4" rgba="0.9 0.3 0.2 0.3"/>
      </default>
    </default>
  </default>

  <worldbody>
    <!-- Platform (the robot's top plate) holding joint 1 at 1.12 m: the foot point sits on the
         ground (z_paper = 1.1 m, the paper's Sec. 6 foot height) when the 2 cm foot touches it. -->
    <body name="mount" pos="0 0 1.12" quat="0 1 0 0" childclass="leg">
      <geom name="mount_plate" class="visual" size="0.12 0.12 0.02" pos="0 0 -0.03"
            rgba="0.35 0.40 0.48 1"/>
      <site name="hip" pos="0 0 0" size="0.01" group="4"/>
      <body name="coxa" pos="0 0 0">
        <!-- Table 1: l1 = 0.1 m, r1 = 0.05 m, m1 = 0.25 kg; 3 x 3 cm bar about its CoM -->
        <inertial pos="0 0 0.05" mass="0.25" diaginertia="0.00022708333 0.00022708333 0.0000375"/>
        <joint name="coxa" class="coxa"/>
        <geom name="coxa" class="visual" size="0.015 0.015 0.05" pos="0 0 0.05"/>
        <body name="femur" pos="0 0 0.1">
          <!-- Table 1: l2 = 0.5 m, r2 = 0.25 m, m2 = 1.25 kg -->
          <inertial pos="0 0 0.25" mass="1.25" diaginertia="0.02613541667 0.02613541667 0.0001875"/>
          <joint name="femur" class="femur"/>
          <geom name="femur" class="visual" size="0.015 0.015 0.25" pos="0 0 0.25"/>
          <body name="tibia" pos="0 0 0.5">
            <!-- Table 1: l3 = 0.7 m, r3 = 0.35 m, m3 = 1.76 kg -->
            <inertial pos="0 0 0.35" mass="1.76" diaginertia="0.07199866667 0.07199866667 0.000264"/>
            <joint name="tibia" class="tibia"/>
            <geom name="tibia" class="visual" size="0.015 0.015 0.35" pos="0 0 0.35"/>
            <!-- Foot point M (Table 1: l3 from joint 3). The contact sphere is massless. -->
            <geom name="foot" class="foot" pos="0 0 0.7"/>
            <site name="foot" class="foot" pos="0 0 0.7"/>
            <!-- Proximity sensor: a rangefinder on the foot looking along the shank (+z_tibia). -->
            <site name="foot_proximity" pos="0 0 0.7" size="0.005" group="4"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="coxa" joint="coxa" class="coxa"/>
    <motor name="femur" joint="femur" class="femur"/>
    <motor name="tibia" joint="tibia" class="tibia"/>
  </actuator>

  <sensor>
    <jointpos name="coxa_pos" joint="coxa"/>
    <jointpos name="femur_pos" joint="femur"/>
    <jointpos name="tibia_pos" joint="tibia"/>
    <jointvel name="coxa_vel" joint="coxa"/>
    <jointvel name="femur_vel" joint="femur"/>
    <jointvel name="tibia_vel" joint="tibia"/>
    <!-- normal ground-reaction force on the foot, N -->
    <touch name="foot_force" site="foot"/>
    <!-- distance along the shank to the nearest surface, m (-1 when nothing is in range) -->
    <rangefinder name="foot_proximity" site="foot_proximity" cutoff="2.0"/>
  </sensor>

</mujoco>

<?xml version="1.0"?>
<!--
  Wolfgang-OP (Hamburg Bit-Bots), 20 DoF - upright robot model, written for this project.

  BASE frame = link "torso": origin midway between the two hip-yaw joint origins (0, +-0.055, 0),
  x forward, y left, z up (identical to Wolfgang's own torso frame, so no shift).

  Our convention: every joint origin has rpy="0 0 0", i.e. at q = 0 every link frame is parallel to
  the torso frame and sits on its joint; joint xyz = world position of the joint minus that of the parent
  joint at q = 0; axis = world axis at q = 0. NOTE: Wolfgang's q = 0 is NOT straight-legged: the shank
  leans 15 deg forward and the foot is pitched 15 deg toe-up. Straight standing pose: LKnee = +0.2618,
  RKnee = -0.2618, all else 0.

  Sources (robots/wolfgang.md = facts sheet): section 1 "Movable joints" (positions, axes, limits,
  damping/friction), section 2 "Rigid bodies" (masses, CoMs, inertias), sections 3-5 (derived geometry,
  foot/cleats, hand), section 6 "Servos" (torque/speed). Positions/axes were taken at full precision from
  the CAD export the sheet was made from (they agree with the sheet's 0.1 mm table within 0.06 mm).

  Decisions / simplifications:
   * Torso mass 3.084 kg (as the Bit-Bots MuJoCo model; URDF CAD says 2.084 kg, the missing ~1 kg is
     battery/cables) -> total 7.117 kg. Torso CoM kept, torso inertia scaled by 3.084/2.084.
   * Inertias: the CAD link-frame tensors rotated into the (torso-aligned) link frames at q = 0.
   * Limits: the URDF values of the facts table. effort / velocity = datasheet stall torque / no-load
     speed at 14.8 V: MX-64(2.0) 7.3 N m / 8.17 rad/s, MX-106(2.0) 10.0 / 5.76, knee XH540-W270
     11.7 N m / 4.82 rad/s (the published URDF has 12.9 / 3.87 for the knee = XM540 numbers).
   * dynamics damping/friction: the published URDF <dynamics> values (per servo class).
   * Axes: components below 2e-4 set to 0 (< 0.012 deg change).
   * Collision geometry: primitives only, one box per link = bounding box of the CAD collision
     primitives of that link (shank/ankle boxes aligned in the straight pose), plus:
     head = plate box (top at z = 0.3635) + tilt-bracket box; forearm = servo/side-plate box + two hand
     discs (r 0.040 at 0.1637 m and r 0.032 at 0.1937 m from the elbow axis, 38 mm thick): reach 0.2257 m
     from the elbow axis = 0.2296 m from the elbow origin (the sheet's "farthest hand point");
     foot = sole plate box (underside 10.5 mm above the cleat tips) + front bracket + ankle-roll bracket
     + 4 cleat spheres r = 0.006 whose lowest points are on the sole plane.
   * Sole plane: 0.050 m below the ankle-pitch axis in the straight pose. The CAD left/right ankles
     differ by 0.25 mm in height; both feet use ONE common sole plane at the mean (z = -0.43032), so
     each foot is 0.050 +- 0.00013 m deep.
   * l_sole / r_sole: on that plane directly below the crossing of the ankle-pitch and ankle-roll axes
     (straight pose: L (0.01874, 0.0535), R (0.01918, -0.0550)), parallel to the torso in the straight
     pose (the fixed joint carries pitch -0.2618 to undo the foot's 15 deg toe-up at q = 0).
     Cleat centres from the facts (section 4; right foot 0.44 mm further forward, CAD asymmetry).
   * l_hand / r_hand: Wolfgang's l_wrist / r_wrist points (0.2264 / 0.2274 m from the elbow origin).
   * imu: at the reference model's "imu_frame_uncalibrated" (-0.0370, -0.0475, 0.224), torso-aligned.
   * No knee torsion spring, no cables; visual elements repeat the collision primitives.
-->
<robot name="wolfgang">
  <link name="torso">
    <inertial>
      <origin xyz="-0.00564 -0.00263 0.10955" rpy="0 0 0"/>
      <mass value="3.084"/>
      <inertia ixx="0.0272159" iyy="0.023497" izz="0.0115475" ixy="-0.000100658" ixz="-0.00208392" iyz="0.000154052"/>
    </inertial>
    <collision>
      <origin xyz="-0.002 0 0.118" rpy="0 0 0"/>
      <geometry><box size="0.196 0.154 0.23"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.002 0 0.118" rpy="0 0 0"/>
      <geometry><box size="0.196 0.154 0.23"/></geometry>
    </visual>
  </link>

  <joint name="HeadPan" type="revolute">
    <parent link="torso"/>
    <child link="neck"/>
    <origin xyz="-0.0095 0 0.2345" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.356" upper="2.356" effort="7.3" velocity="8.17"/>
    <dynamics damping="0.65" friction="1.73"/>
  </joint>
  <link name="neck">
    <inertial>
      <origin xyz="0.01869 0.000077 0.02201" rpy="0 0 0"/>
      <mass value="0.14823"/>
      <inertia ixx="3.8936e-05" iyy="5.7632e-05" izz="6.2541e-05" ixy="5.28723e-07" ixz="-4.957e-06" iyz="-2.2829e-08"/>
    </inertial>
    <collision>
      <origin xyz="0.01725 0 0.02205" rpy="0 0 0"/>
      <geometry><box size="0.0635 0.041 0.0441"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.01725 0 0.02205" rpy="0 0 0"/>
      <geometry><box size="0.0635 0.041 0.0441"/></geometry>
    </visual>
  </link>

  <joint name="HeadTilt" type="revolute">
    <parent link="neck"/>
    <child link="head"/>
    <origin xyz="0.036 -0.0235 0.024" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.923" upper="1.24" effort="7.3" velocity="8.17"/>
    <dynamics damping="0.65" friction="1.73"/>
  </joint>
  <link name="head">
    <inertial>
      <origin xyz="0.000412 0.02006 0.06749" rpy="0 0 0"/>
      <mass value="0.30136"/>
      <inertia ixx="0.00034427" iyy="0.0004219" izz="0.00033371" ixy="-1.05832e-06" ixz="-2.0726e-05" iyz="-5.11721e-05"/>
    </inertial>
    <collision>
      <origin xyz="0.0008 0.0235 0.0775" rpy="0 0 0"/>
      <geometry><box size="0.127 0.0592 0.055"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.0008 0.0235 0.0775" rpy="0 0 0"/>
      <geometry><box size="0.127 0.0592 0.055"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0.017 0.0125" rpy="0 0 0"/>
      <geometry><box size="0.03 0.073 0.075"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 0.017 0.0125" rpy="0 0 0"/>
      <geometry><box size="0.03 0.073 0.075"/></geometry>
    </visual>
  </link>

  <joint name="LShoulderPitch" type="revolute">
    <parent link="torso"/>
    <child link="l_shoulder"/>
    <origin xyz="-0.0015 0.0765 0.2035" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.142" upper="3.142" effort="7.3" velocity="8.17"/>
    <dynamics damping="0.65" friction="1.73"/>
  </joint>
  <link name="l_shoulder">
    <inertial>
      <origin xyz="0.01354 0.0284 -0.000002" rpy="0 0 0"/>
      <mass value="0.04145"/>
      <inertia ixx="1.8547e-05" iyy="2.7665e-05" izz="3.4957e-05" ixy="-7.63058e-06" ixz="9.61641e-10" iyz="8.91177e-10"/>
    </inertial>
    <collision>
      <origin xyz="0 0.0335 0" rpy="0 0 0"/>
      <geometry><box size="0.0639 0.067 0.05"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 0.0335 0" rpy="0 0 0"/>
      <geometry><box size="0.0639 0.067 0.05"/></geometry>
    </visual>
  </link>

  <joint name="LShoulderRoll" type="revolute">
    <parent link="l_shoulder"/>
    <child link="l_upper_arm"/>
    <origin xyz="0.01695 0.042 0" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-3.142" upper="0.33" effort="7.3" velocity="8.17"/>
    <dynamics damping="0.65" friction="1.73"/>
  </joint>
  <link name="l_upper_arm">
    <inertial>
      <origin xyz="-0.02392 0.000098 -0.03258" rpy="0 0 0"/>
      <mass value="0.2285"/>
      <inertia ixx="0.00037113" iyy="0.00024146" izz="0.00017949" ixy="7.48782e-08" ixz="-2.79779e-06" iyz="8.09334e-07"/>
    </inertial>
    <collision>
      <origin xyz="-0.0235 0 -0.0755" rpy="0 0 0"/>
      <geometry><box size="0.041 0.0525 0.177"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.0235 0 -0.0755" rpy="0 0 0"/>
      <geometry><box size="0.041 0.0525 0.177"/></geometry>
    </visual>
  </link>

  <joint name="LElbow" type="revolute">
    <parent link="l_upper_arm"/>
    <child link="l_forearm"/>
    <origin xyz="-0.0235 -0.024 -0.144" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.571" upper="0.78" effort="7.3" velocity="8.17"/>
    <dynamics damping="0.65" friction="1.73"/>
  </joint>
  <link name="l_forearm">
    <inertial>
      <origin xyz="0.06051 0.023559 -0.000436" rpy="0 0 0"/>
      <mass value="0.20777"/>
      <inertia ixx="8.90319e-05" iyy="0.0011008" izz="0.001088" ixy="-2.2161e-08" ixz="1.14803e-05" iyz="-5.11367e-09"/>
    </inertial>
    <collision>
      <origin xyz="0.06135 0.0235 -0.0015" rpy="0 0 0"/>
      <geometry><box size="0.1486 0.041 0.044"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.06135 0.0235 -0.0015" rpy="0 0 0"/>
      <geometry><box size="0.1486 0.041 0.044"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.16368 0.0235 0" rpy="1.570796 0 0"/>
      <geometry><cylinder radius="0.04" length="0.038"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.16368 0.0235 0" rpy="1.570796 0 0"/>
      <geometry><cylinder radius="0.04" length="0.038"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.19368 0.0235 0" rpy="1.570796 0 0"/>
      <geometry><cylinder radius="0.032" length="0.038"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.19368 0.0235 0" rpy="1.570796 0 0"/>
      <geometry><cylinder radius="0.032" length="0.038"/></geometry>
    </visual>
  </link>

  <joint name="RShoulderPitch" type="revolute">
    <parent link="torso"/>
    <child link="r_shoulder"/>
    <origin xyz="-0.0015 -0.0765 0.2035" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.142" upper="3.142" effort="7.3" velocity="8.17"/>
    <dynamics damping="0.65" friction="1.73"/>
  </joint>
  <link name="r_shoulder">
    <inertial>
      <origin xyz="0.01354 -0.0284 -0.000002" rpy="0 0 0"/>
      <mass value="0.04145"/>
      <inertia ixx="1.8547e-05" iyy="2.7665e-05" izz="3.4957e-05" ixy="7.63058e-06" ixz="9.41392e-10" iyz="-8.71828e-10"/>
    </inertial>
    <collision>
      <origin xyz="0 -0.0335 0" rpy="0 0 0"/>
      <geometry><box size="0.0639 0.067 0.05"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 -0.0335 0" rpy="0 0 0"/>
      <geometry><box size="0.0639 0.067 0.05"/></geometry>
    </visual>
  </link>

  <joint name="RShoulderRoll" type="revolute">
    <parent link="r_shoulder"/>
    <child link="r_upper_arm"/>
    <origin xyz="0.01695 -0.042 0" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.33" upper="3.142" effort="7.3" velocity="8.17"/>
    <dynamics damping="0.65" friction="1.73"/>
  </joint>
  <link name="r_upper_arm">
    <inertial>
      <origin xyz="-0.02392 0.000098 -0.03258" rpy="0 0 0"/>
      <mass value="0.2285"/>
      <inertia ixx="0.00037113" iyy="0.00024146" izz="0.00017949" ixy="7.55798e-08" ixz="-2.7992e-06" iyz="8.09483e-07"/>
    </inertial>
    <collision>
      <origin xyz="-0.0235 0 -0.0755" rpy="0 0 0"/>
      <geometry><box size="0.041 0.0525 0.177"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.0235 0 -0.0755" rpy="0 0 0"/>
      <geometry><box size="0.041 0.0525 0.177"/></geometry>
    </visual>
  </link>

  <joint name="RElbow" type="revolute">
    <parent link="r_upper_arm"/>
    <child link="r_forearm"/>
    <origin xyz="-0.023501 0.024 -0.144" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.78" upper="1.571" effort="7.3" velocity="8.17"/>
    <dynamics damping="0.65" friction="1.73"/>
  </joint>
  <link name="r_forearm">
    <inertial>
      <origin xyz="0.06051 -0.02356 -0.000436" rpy="0 0 0"/>
      <mass value="0.20777"/>
      <inertia ixx="8.9032e-05" iyy="0.0011008" izz="0.001088" ixy="2.95779e-08" ixz="-1.15823e-06" iyz="4.96489e-09"/>
    </inertial>
    <collision>
      <origin xyz="0.06135 -0.0235 -0.0015" rpy="0 0 0"/>
      <geometry><box size="0.1486 0.041 0.044"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.06135 -0.0235 -0.0015" rpy="0 0 0"/>
      <geometry><box size="0.1486 0.041 0.044"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.16368 -0.0235 0" rpy="1.570796 0 0"/>
      <geometry><cylinder radius="0.04" length="0.038"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.16368 -0.0235 0" rpy="1.570796 0 0"/>
      <geometry><cylinder radius="0.04" length="0.038"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.19368 -0.0235 0" rpy="1.570796 0 0"/>
      <geometry><cylinder radius="0.032" length="0.038"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.19368 -0.0235 0" rpy="1.570796 0 0"/>
      <geometry><cylinder radius="0.032" length="0.038"/></geometry>
    </visual>
  </link>

  <joint name="LHipYaw" type="revolute">
    <parent link="torso"/>
    <child link="l_pelvis"/>
    <origin xyz="0 0.055 0" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-1.571" upper="1.571" effort="10" velocity="5.76"/>
    <dynamics damping="1.23" friction="2.55"/>
  </joint>
  <link name="l_pelvis">
    <inertial>
      <origin xyz="0 0 -0.01031" rpy="0 0 0"/>
      <mass value="0.06897"/>
      <inertia ixx="2.1896e-05" iyy="0.00011052" izz="0.00010714" ixy="3.06799e-15" ixz="2.4447e-14" iyz="5.32536e-11"/>
    </inertial>
    <collision>
      <origin xyz="0 0.002 -0.0249" rpy="0 0 0"/>
      <geometry><box size="0.1 0.05 0.055"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 0.002 -0.0249" rpy="0 0 0"/>
      <geometry><box size="0.1 0.05 0.055"/></geometry>
    </visual>
  </link>

  <joint name="LHipRoll" type="revolute">
    <parent link="l_pelvis"/>
    <child link="l_hip"/>
    <origin xyz="-0.046 0 -0.0414" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.6" upper="1.9" effort="10" velocity="5.76"/>
    <dynamics damping="1.23" friction="2.55"/>
  </joint>
  <link name="l_hip">
    <inertial>
      <origin xyz="0.04864 0.000003 -0.01553" rpy="0 0 0"/>
      <mass value="0.31981"/>
      <inertia ixx="0.00012133" iyy="0.00026867" izz="0.0002681" ixy="-6.18223e-07" ixz="-3.88281e-06" iyz="7.41128e-08"/>
    </inertial>
    <collision>
      <origin xyz="0.0461 0 -0.01805" rpy="0 0 0"/>
      <geometry><box size="0.0862 0.046 0.0651"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.0461 0 -0.01805" rpy="0 0 0"/>
      <geometry><box size="0.0862 0.046 0.0651"/></geometry>
    </visual>
  </link>

  <joint name="LHipPitch" type="revolute">
    <parent link="l_hip"/>
    <child link="l_thigh"/>
    <origin xyz="0.0691 -0.026 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.79" upper="2.77" effort="10" velocity="5.76"/>
    <dynamics damping="1.23" friction="2.55"/>
  </joint>
  <link name="l_thigh">
    <inertial>
      <origin xyz="0.00463 0.026319 -0.13297" rpy="0 0 0"/>
      <mass value="0.24231"/>
      <inertia ixx="0.00049511" iyy="0.0004546" izz="0.00012083" ixy="-2.53388e-06" ixz="2.8069e-05" iyz="4.33257e-06"/>
    </inertial>
    <!-- Between the side plates the thigh is 57 mm wide; only the knee servo's horn (r 14 mm,
         near the knee) sticks out 22 mm further. -->
    <collision>
      <origin xyz="0.003936 0.0245 -0.085601" rpy="0 0 0"/>
      <geometry><box size="0.06897 0.057 0.2072"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.014 0.064 -0.138" rpy="0 0 0"/>
      <geometry><box size="0.028 0.022 0.028"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.003936 0.0245 -0.085601" rpy="0 0 0"/>
      <geometry><box size="0.06897 0.057 0.2072"/></geometry>
    </visual>
  </link>

  <joint name="LKnee" type="revolute">
    <parent link="l_thigh"/>
    <child link="l_shank"/>
    <origin xyz="-0.004356 0.048999 -0.168793" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.2" upper="2.8" effort="11.7" velocity="4.82"/>
    <dynamics damping="2.92" friction="1.49"/>
  </joint>
  <link name="l_shank">
    <inertial>
      <origin xyz="0.017343 -0.01887 -0.05924" rpy="0 0 0"/>
      <mass value="0.08806"/>
      <inertia ixx="0.000275439" iyy="0.00023892" izz="8.57023e-05" ixy="5.50766e-06" ixz="4.44823e-05" iyz="-2.48702e-05"/>
    </inertial>
    <collision>
      <origin xyz="0.022 -0.0135 -0.082104" rpy="0 -0.2618 0"/>
      <geometry><box size="0.048 0.078 0.206"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.022 -0.0135 -0.082104" rpy="0 -0.2618 0"/>
      <geometry><box size="0.048 0.078 0.206"/></geometry>
    </visual>
  </link>

  <joint name="LAnklePitch" type="revolute">
    <parent link="l_shank"/>
    <child link="l_ankle"/>
    <origin xyz="0.043999 -0.0505 -0.164207" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.42" upper="0.37" effort="10" velocity="5.76"/>
    <dynamics damping="1.23" friction="2.55"/>
  </joint>
  <link name="l_ankle">
    <inertial>
      <origin xyz="-0.023782 0.02601 0.009705" rpy="0 0 0"/>
      <mass value="0.31981"/>
      <inertia ixx="0.000124659" iyy="0.00027281" izz="0.000260531" ixy="-4.6328e-07" ixz="-3.3982e-05" iyz="-8.73781e-07"/>
    </inertial>
    <collision>
      <origin xyz="-0.026888 0.026 0.011482" rpy="0 -0.2618 0"/>
      <geometry><box size="0.0862 0.046 0.0651"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.026888 0.026 0.011482" rpy="0 -0.2618 0"/>
      <geometry><box size="0.0862 0.046 0.0651"/></geometry>
    </visual>
  </link>

  <joint name="LAnkleRoll" type="revolute">
    <!-- The roll axis at exactly 15° through the pitch axis: the axes meet, as designed (the
         published figures, rounded, miss each other by 0.6 µm). -->
    <parent link="l_ankle"/>
    <child link="l_foot"/>
    <origin xyz="-0.066745 0.026001 -0.0178842688488" rpy="0 0 0"/>
    <axis xyz="-0.96592582628907 0 -0.25881904510252"/>
    <limit lower="-1.58" upper="1.4" effort="10" velocity="5.76"/>
    <dynamics damping="1.23" friction="2.55"/>
  </joint>
  <link name="l_foot">
    <inertial>
      <origin xyz="0.095664 0.01211 -0.00558" rpy="0 0 0"/>
      <mass value="0.27488"/>
      <inertia ixx="0.000400784" iyy="0.00094164" izz="0.00115438" ixy="-3.22806e-05" ixz="-0.00023861" iyz="-3.14983e-06"/>
    </inertial>
    <collision>
      <origin xyz="0.092405 0.015 -0.012639" rpy="0 -0.2618 0"/>
      <geometry><box size="0.19897 0.106 0.007"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.092405 0.015 -0.012639" rpy="0 -0.2618 0"/>
      <geometry><box size="0.19897 0.106 0.007"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.121106 0.015 0.012545" rpy="0 -0.2618 0"/>
      <geometry><box size="0.04 0.106 0.019"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.121106 0.015 0.012545" rpy="0 -0.2618 0"/>
      <geometry><box size="0.04 0.106 0.019"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.047015 0 0.002957" rpy="0 -0.2618 0"/>
      <geometry><box size="0.11736 0.025 0.04663"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.047015 0 0.002957" rpy="0 -0.2618 0"/>
      <geometry><box size="0.11736 0.025 0.04663"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.004659 0.060501 -0.044433" rpy="0 -0.2618 0"/>
      <geometry><sphere radius="0.006"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.004659 0.060501 -0.044433" rpy="0 -0.2618 0"/>
      <geometry><sphere radius="0.006"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.18239 0.0605 0.00319" rpy="0 -0.2618 0"/>
      <geometry><sphere radius="0.006"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.18239 0.0605 0.00319" rpy="0 -0.2618 0"/>
      <geometry><sphere radius="0.006"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.182389 -0.0295 0.00319" rpy="0 -0.2618 0"/>
      <geometry><sphere radius="0.006"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.182389 -0.0295 0.00319" rpy="0 -0.2618 0"/>
      <geometry><sphere radius="0.006"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.004659 -0.029499 -0.044433" rpy="0 -0.2618 0"/>
      <geometry><sphere radius="0.006"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.004659 -0.029499 -0.044433" rpy="0 -0.2618 0"/>
      <geometry><sphere radius="0.006"/></geometry>
    </visual>
  </link>

  <joint name="RHipYaw" type="revolute">
    <parent link="torso"/>
    <child link="r_pelvis"/>
    <origin xyz="0 -0.055 0" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-1.571" upper="1.571" effort="10" velocity="5.76"/>
    <dynamics damping="1.23" friction="2.55"/>
  </joint>
  <link name="r_pelvis">
    <inertial>
      <origin xyz="0 0 -0.01031" rpy="0 0 0"/>
      <mass value="0.06897"/>
      <inertia ixx="2.1896e-05" iyy="0.00011052" izz="0.00010714" ixy="3.06799e-15" ixz="2.4447e-14" iyz="5.32536e-11"/>
    </inertial>
    <collision>
      <origin xyz="0 0.002 -0.0249" rpy="0 0 0"/>
      <geometry><box size="0.1 0.05 0.055"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 0.002 -0.0249" rpy="0 0 0"/>
      <geometry><box size="0.1 0.05 0.055"/></geometry>
    </visual>
  </link>

  <joint name="RHipRoll" type="revolute">
    <parent link="r_pelvis"/>
    <child link="r_hip"/>
    <origin xyz="-0.046 0 -0.0414" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.9" upper="1.6" effort="10" velocity="5.76"/>
    <dynamics damping="1.23" friction="2.55"/>
  </joint>
  <link name="r_hip">
    <inertial>
      <origin xyz="0.04864 -0.000014 -0.01553" rpy="0 0 0"/>
      <mass value="0.31981"/>
      <inertia ixx="0.00012133" iyy="0.00026863" izz="0.00026805" ixy="6.67777e-07" ixz="-3.87649e-06" iyz="-6.08421e-08"/>
    </inertial>
    <collision>
      <origin xyz="0.0461 0 -0.01805" rpy="0 0 0"/>
      <geometry><box size="0.0862 0.046 0.0651"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.0461 0 -0.01805" rpy="0 0 0"/>
      <geometry><box size="0.0862 0.046 0.0651"/></geometry>
    </visual>
  </link>

  <joint name="RHipPitch" type="revolute">
    <parent link="r_hip"/>
    <child link="r_thigh"/>
    <origin xyz="0.0691 0.0265 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.77" upper="0.79" effort="10" velocity="5.76"/>
    <dynamics damping="1.23" friction="2.55"/>
  </joint>
  <link name="r_thigh">
    <inertial>
      <origin xyz="0.00494 -0.028321 -0.13314" rpy="0 0 0"/>
      <mass value="0.24231"/>
      <inertia ixx="0.00050172" iyy="0.00045893" izz="0.00011341" ixy="8.33594e-06" ixz="1.6775e-05" iyz="-4.69162e-06"/>
    </inertial>
    <collision>
      <origin xyz="0.004153 -0.0265 -0.085725" rpy="0 0 0"/>
      <geometry><box size="0.06941 0.057 0.20745"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.014 -0.066 -0.138" rpy="0 0 0"/>
      <geometry><box size="0.028 0.022 0.028"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.004153 -0.0265 -0.085725" rpy="0 0 0"/>
      <geometry><box size="0.06941 0.057 0.20745"/></geometry>
    </visual>
  </link>

  <joint name="RKnee" type="revolute">
    <parent link="r_thigh"/>
    <child link="r_shank"/>
    <origin xyz="-0.003923 -0.051001 -0.169043" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.8" upper="0.2" effort="11.7" velocity="4.82"/>
    <dynamics damping="2.92" friction="1.49"/>
  </joint>
  <link name="r_shank">
    <inertial>
      <origin xyz="0.017343 0.01836 -0.05924" rpy="0 0 0"/>
      <mass value="0.08806"/>
      <inertia ixx="0.000274905" iyy="0.00023891" izz="8.52477e-05" ixy="-6.29721e-06" ixz="4.45196e-05" iyz="2.66356e-05"/>
    </inertial>
    <collision>
      <origin xyz="0.022 0.0135 -0.082104" rpy="0 -0.2618 0"/>
      <geometry><box size="0.048 0.078 0.206"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.022 0.0135 -0.082104" rpy="0 -0.2618 0"/>
      <geometry><box size="0.048 0.078 0.206"/></geometry>
    </visual>
  </link>

  <joint name="RAnklePitch" type="revolute">
    <parent link="r_shank"/>
    <child link="r_ankle"/>
    <origin xyz="0.044 0.050499 -0.164208" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.37" upper="1.42" effort="10" velocity="5.76"/>
    <dynamics damping="1.23" friction="2.55"/>
  </joint>
  <link name="r_ankle">
    <inertial>
      <origin xyz="-0.023782 -0.026 0.009706" rpy="0 0 0"/>
      <mass value="0.31981"/>
      <inertia ixx="0.000124663" iyy="0.00027286" izz="0.000260577" ixy="3.97099e-07" ixz="-3.39953e-05" iyz="8.77727e-07"/>
    </inertial>
    <collision>
      <origin xyz="-0.026888 -0.026 0.011482" rpy="0 -0.2618 0"/>
      <geometry><box size="0.0862 0.046 0.0651"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.026888 -0.026 0.011482" rpy="0 -0.2618 0"/>
      <geometry><box size="0.0862 0.046 0.0651"/></geometry>
    </visual>
  </link>

  <joint name="RAnkleRoll" type="revolute">
    <!-- The roll axis at exactly 15° through the pitch axis: the axes meet, as designed (the
         published figures, rounded, miss each other by 0.6 µm). -->
    <parent link="r_ankle"/>
    <child link="r_foot"/>
    <origin xyz="-0.066745 -0.026 -0.0178842688488" rpy="0 0 0"/>
    <axis xyz="-0.96592582628907 0 -0.25881904510252"/>
    <limit lower="-1.4" upper="1.58" effort="10" velocity="5.76"/>
    <dynamics damping="1.23" friction="2.55"/>
  </joint>
  <link name="r_foot">
    <inertial>
      <origin xyz="0.095664 -0.01205 -0.00558" rpy="0 0 0"/>
      <mass value="0.27488"/>
      <inertia ixx="0.000401257" iyy="0.00094164" izz="0.00115487" ixy="3.30486e-05" ixz="-0.000238619" iyz="3.41658e-06"/>
    </inertial>
    <collision>
      <origin xyz="0.092341 -0.015 -0.012398" rpy="0 -0.2618 0"/>
      <geometry><box size="0.19897 0.106 0.007"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.092341 -0.015 -0.012398" rpy="0 -0.2618 0"/>
      <geometry><box size="0.19897 0.106 0.007"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.121047 -0.015 0.012788" rpy="0 -0.2618 0"/>
      <geometry><box size="0.04 0.106 0.019"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.121047 -0.015 0.012788" rpy="0 -0.2618 0"/>
      <geometry><box size="0.04 0.106 0.019"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.046773 0 0.003021" rpy="0 -0.2618 0"/>
      <geometry><box size="0.11692 0.025 0.04638"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.046773 0 0.003021" rpy="0 -0.2618 0"/>
      <geometry><box size="0.11692 0.025 0.04638"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.004595 0.0305 -0.044192" rpy="0 -0.2618 0"/>
      <geometry><sphere radius="0.006"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.004595 0.0305 -0.044192" rpy="0 -0.2618 0"/>
      <geometry><sphere radius="0.006"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.182325 0.0305 0.003431" rpy="0 -0.2618 0"/>
      <geometry><sphere radius="0.006"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.182325 0.0305 0.003431" rpy="0 -0.2618 0"/>
      <geometry><sphere radius="0.006"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.182325 -0.0595 0.003431" rpy="0 -0.2618 0"/>
      <geometry><sphere radius="0.006"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.182325 -0.0595 0.003431" rpy="0 -0.2618 0"/>
      <geometry><sphere radius="0.006"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.004595 -0.0595 -0.044192" rpy="0 -0.2618 0"/>
      <geometry><sphere radius="0.006"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.004595 -0.0595 -0.044192" rpy="0 -0.2618 0"/>
      <geometry><sphere radius="0.006"/></geometry>
    </visual>
  </link>

  <!-- ===== fixed frames (no inertia) ===== -->
  <!-- l_sole: on the sole plane (cleat tips) below the ankle-pitch/ankle-roll axis crossing, torso-parallel in the straight pose (knee +0.2618); rpy undoes the 15 deg toe-up foot pitch of q=0 -->
  <joint name="l_sole_fixed" type="fixed">
    <parent link="l_foot"/>
    <child link="l_sole"/>
    <origin xyz="0.079719 0 -0.030533" rpy="0 -0.2618 0"/>
  </joint>
  <link name="l_sole"/>
  <!-- r_sole: on the sole plane (cleat tips) below the ankle-pitch/ankle-roll axis crossing, torso-parallel in the straight pose (knee -0.2618); rpy undoes the 15 deg toe-up foot pitch of q=0 -->
  <joint name="r_sole_fixed" type="fixed">
    <parent link="r_foot"/>
    <child link="r_sole"/>
    <origin xyz="0.079654 0 -0.030291" rpy="0 -0.2618 0"/>
  </joint>
  <link name="r_sole"/>
  <!-- l_hand: Wolfgang l_wrist frame (0.2264 m from the elbow origin), torso-aligned at q=0 -->
  <joint name="l_hand_fixed" type="fixed">
    <parent link="l_forearm"/>
    <child link="l_hand"/>
    <origin xyz="0.225182 0.023498 0.000001" rpy="0 0 0"/>
  </joint>
  <link name="l_hand"/>
  <!-- r_hand: Wolfgang r_wrist frame (0.2274 m from the elbow origin), torso-aligned at q=0 -->
  <joint name="r_hand_fixed" type="fixed">
    <parent link="r_forearm"/>
    <child link="r_hand"/>
    <origin xyz="0.226182 -0.023499 -0.000001" rpy="0 0 0"/>
  </joint>
  <link name="r_hand"/>
  <!-- head_top: top face of the head box, 0.3635 m above the base origin -->
  <joint name="head_top_fixed" type="fixed">
    <parent link="head"/>
    <child link="head_top"/>
    <origin xyz="0.00078 0.0235 0.105" rpy="0 0 0"/>
  </joint>
  <link name="head_top"/>
  <!-- imu: position of the reference model's imu_frame_uncalibrated (uncalibrated mounting, rotation ~0 -> torso-aligned) -->
  <joint name="imu_fixed" type="fixed">
    <parent link="torso"/>
    <child link="imu"/>
    <origin xyz="-0.036975 -0.047461 0.224" rpy="0 0 0"/>
  </joint>
  <link name="imu"/>
</robot>

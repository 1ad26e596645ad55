<?xml version="1.0"?>
<!--
  Sigmaban+ 2019 (Rhoban), real-robot CAD model, 20 DoF, 5.24 kg - upright robot model, written for this project.

  BASE frame = link "torso": origin midway between the two hip-yaw joint origins, x forward, y left, z up.
  Rhoban's trunk frame has its origin at the hip centre (hip-pitch axes at z = 0) and the hip-yaw origins
  at (0, +-0.0464, 0.040): every position here = trunk-frame position + (0, 0, -0.040).

  Our convention: every joint origin has rpy="0 0 0" (at q = 0 all link frames are parallel to the torso
  frame and sit on their joint); xyz = world position of the joint minus that of the parent joint at
  q = 0; axis = world axis at q = 0. q = 0 is the straight standing pose (arms hanging).

  Sources (robots/sigmaban.md): section 1 "Movable joints - 2019 real-robot model", section 2 "Rigid
  bodies - 2019" (masses, CoMs, inertias), sections 3-5 (derived geometry, feet/cleats, hand),
  section 6 "Servos" (+ BAM identification). Positions at full CAD precision (agree with the 0.1 mm
  table within 0.03 mm).

  Decisions / simplifications:
   * JOINT LIMITS: the 2019 model has none; these are the Sigmaban 2023 limits of the facts sheet
     (section 1). Their sign conventions were checked against the 2019 axes (knee 0..pi flexes,
     elbow negative flexes, shoulder/hip roll positive on the left = outward).
   * effort / velocity = datasheet stall torque / no-load speed at 14.8 V (4S LiPo, the CAD contains a
     "lipo_4s_2800mah" part; the sheet says the supply voltage was not found): MX-106 10.0 N m /
     5.76 rad/s (hip roll, hip pitch, knee, ankles), MX-64 7.3 N m / 8.17 rad/s (hip yaw, arms, head).
   * dynamics: damping = BAM viscous friction, friction = BAM Coulomb friction of the servo.
   * Inertias: the CAD link-frame tensors rotated into our torso-aligned link frames.
   * Collision geometry: primitives only: one box per link = bounding box of that link's CAD collision
     primitives, plus: head = camera-plate box (top 0.3261 m above base) + tilt servo box; forearm =
     MX-64 box + plate + hand cylinder r 0.012 x 0.030 (reach 0.153 m from the elbow axis = 0.158 m
     from the elbow origin, the sheet's "farthest hand point"); foot = plate 0.155 x 0.090 x 0.003 +
     motor bracket + toe guard + 4 cleat spheres r = 0.008 (cleat centres from section 4) with their
     lowest points on the sole plane, 0.060 m below the ankle axes (plate underside 17 mm above it).
   * l_sole / r_sole: on the sole plane below the ankle pitch/roll crossing (0, +-0.0464).
   * l_hand / r_hand: lowest point of the hand cylinder at q = 0 (contact point when pushing up).
   * imu: ASSUMED position (the facts give none): at the CAD's Dynamixel/sensor board, torso-aligned.
-->
<robot name="sigmaban">
  <link name="torso">
    <inertial>
      <origin xyz="-0.009617 0.000301 0.09758" rpy="0 0 0"/>
      <mass value="1.74266"/>
      <inertia ixx="0.0094495" iyy="0.0086092" izz="0.0052181" ixy="4.0362e-07" ixz="-0.00070268" iyz="3.157e-05"/>
    </inertial>
    <collision>
      <origin xyz="-0.018102 -0.000293 0.10095" rpy="0 0 0"/>
      <geometry><box size="0.13195 0.14059 0.1949"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.018102 -0.000293 0.10095" rpy="0 0 0"/>
      <geometry><box size="0.13195 0.14059 0.1949"/></geometry>
    </visual>
  </link>

  <joint name="head_yaw" type="revolute">
    <parent link="torso"/>
    <child link="neck"/>
    <origin xyz="0.025873 0 0.1893" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.094" upper="2.094" effort="7.3" velocity="8.17"/>
    <dynamics damping="0.0117" friction="0.09"/>
  </joint>
  <link name="neck">
    <inertial>
      <origin xyz="0 0 0.01289" rpy="0 0 0"/>
      <mass value="0.03621"/>
      <inertia ixx="2.239e-05" iyy="9.3335e-06" izz="1.8813e-05" ixy="3.46694e-11" ixz="-1.00697e-12" iyz="-9.7683e-12"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.0225" rpy="0 0 0"/>
      <geometry><box size="0.0275 0.053 0.045"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 0 0.0225" rpy="0 0 0"/>
      <geometry><box size="0.0275 0.053 0.045"/></geometry>
    </visual>
  </link>

  <joint name="head_pitch" type="revolute">
    <parent link="neck"/>
    <child link="head"/>
    <origin xyz="0 0.0235 0.04" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.785" upper="1.571" effort="7.3" velocity="8.17"/>
    <dynamics damping="0.0117" friction="0.09"/>
  </joint>
  <link name="head">
    <inertial>
      <origin xyz="0.0011 -0.02185 0.02304" rpy="0 0 0"/>
      <mass value="0.24455"/>
      <inertia ixx="0.00035398" iyy="0.00035331" izz="9.28629e-05" ixy="9.73059e-07" ixz="-1.23831e-05" iyz="1.8244e-05"/>
    </inertial>
    <collision>
      <origin xyz="0.000027 -0.0235 0.0698" rpy="0 0 0"/>
      <geometry><box size="0.083 0.04 0.054"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.000027 -0.0235 0.0698" rpy="0 0 0"/>
      <geometry><box size="0.083 0.04 0.054"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.000027 -0.0235 0.015" rpy="0 0 0"/>
      <geometry><box size="0.029 0.04 0.05"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.000027 -0.0235 0.015" rpy="0 0 0"/>
      <geometry><box size="0.029 0.04 0.05"/></geometry>
    </visual>
  </link>

  <joint name="left_shoulder_pitch" type="revolute">
    <parent link="torso"/>
    <child link="l_shoulder"/>
    <origin xyz="0.020873 0.0735 0.1644" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.182" upper="2.182" effort="7.3" velocity="8.17"/>
    <dynamics damping="0.0117" friction="0.09"/>
  </joint>
  <link name="l_shoulder">
    <inertial>
      <origin xyz="0 0.01678 -0.00486" rpy="0 0 0"/>
      <mass value="0.0429"/>
      <inertia ixx="1.5799e-05" iyy="2.5004e-05" izz="2.8498e-05" ixy="3.3812e-11" ixz="1.38164e-11" iyz="3.76141e-06"/>
    </inertial>
    <collision>
      <origin xyz="0 0.003 0" rpy="0 0 0"/>
      <geometry><box size="0.047 0.006 0.0275"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 0.003 0" rpy="0 0 0"/>
      <geometry><box size="0.047 0.006 0.0275"/></geometry>
    </visual>
  </link>

  <joint name="left_shoulder_roll" type="revolute">
    <parent link="l_shoulder"/>
    <child link="l_upper_arm"/>
    <origin xyz="0.0225 0.035 -0.03" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.262" upper="1.309" effort="7.3" velocity="8.17"/>
    <dynamics damping="0.0117" friction="0.09"/>
  </joint>
  <link name="l_upper_arm">
    <inertial>
      <origin xyz="-0.02285 0 -0.01089" rpy="0 0 0"/>
      <mass value="0.18303"/>
      <inertia ixx="0.00021499" iyy="0.00023633" izz="4.87362e-05" ixy="4.89856e-07" ixz="-3.57994e-05" iyz="-8.4072e-07"/>
    </inertial>
    <collision>
      <origin xyz="-0.0235 0 -0.0585" rpy="0 0 0"/>
      <geometry><box size="0.04 0.03 0.137"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.0235 0 -0.0585" rpy="0 0 0"/>
      <geometry><box size="0.04 0.03 0.137"/></geometry>
    </visual>
  </link>

  <joint name="left_elbow" type="revolute">
    <parent link="l_upper_arm"/>
    <child link="l_forearm"/>
    <origin xyz="-0.001674 0.0235 -0.112" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.793" upper="0.262" effort="7.3" velocity="8.17"/>
    <dynamics damping="0.0117" friction="0.09"/>
  </joint>
  <link name="l_forearm">
    <inertial>
      <origin xyz="-0.00233 -0.02149 -0.02158" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.00048671" iyy="0.0004737" izz="5.20133e-05" ixy="-1.42464e-06" ixz="-3.73161e-05" iyz="-1.78017e-05"/>
    </inertial>
    <collision>
      <origin xyz="0 -0.0235 -0.015" rpy="0 0 0"/>
      <geometry><box size="0.029 0.04 0.05"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 -0.0235 -0.015" rpy="0 0 0"/>
      <geometry><box size="0.029 0.04 0.05"/></geometry>
    </visual>
    <collision>
      <origin xyz="-0.0165 -0.0235 -0.0985" rpy="0 0 0"/>
      <geometry><box size="0.003 0.03 0.085"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.0165 -0.0235 -0.0985" rpy="0 0 0"/>
      <geometry><box size="0.003 0.03 0.085"/></geometry>
    </visual>
    <collision>
      <origin xyz="-0.0075 -0.0235 -0.141" rpy="1.570796 0 0"/>
      <geometry><cylinder radius="0.012" length="0.03"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.0075 -0.0235 -0.141" rpy="1.570796 0 0"/>
      <geometry><cylinder radius="0.012" length="0.03"/></geometry>
    </visual>
  </link>

  <joint name="right_shoulder_pitch" type="revolute">
    <parent link="torso"/>
    <child link="r_shoulder"/>
    <origin xyz="0.020873 -0.074087 0.1644" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.182" upper="2.182" effort="7.3" velocity="8.17"/>
    <dynamics damping="0.0117" friction="0.09"/>
  </joint>
  <link name="r_shoulder">
    <inertial>
      <origin xyz="0 -0.01678 -0.00486" rpy="0 0 0"/>
      <mass value="0.0429"/>
      <inertia ixx="1.5799e-05" iyy="2.5004e-05" izz="2.8498e-05" ixy="-3.3812e-11" ixz="1.38164e-11" iyz="-3.76141e-06"/>
    </inertial>
    <collision>
      <origin xyz="0 -0.003 0" rpy="0 0 0"/>
      <geometry><box size="0.047 0.006 0.0275"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 -0.003 0" rpy="0 0 0"/>
      <geometry><box size="0.047 0.006 0.0275"/></geometry>
    </visual>
  </link>

  <joint name="right_shoulder_roll" type="revolute">
    <parent link="r_shoulder"/>
    <child link="r_upper_arm"/>
    <origin xyz="0.0225 -0.035 -0.03" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.309" upper="0.262" effort="7.3" velocity="8.17"/>
    <dynamics damping="0.0117" friction="0.09"/>
  </joint>
  <link name="r_upper_arm">
    <inertial>
      <origin xyz="-0.02296 0 -0.01089" rpy="0 0 0"/>
      <mass value="0.18303"/>
      <inertia ixx="0.00021499" iyy="0.00023684" izz="4.92438e-05" ixy="4.90129e-07" ixz="-3.72206e-05" iyz="-8.3934e-07"/>
    </inertial>
    <collision>
      <origin xyz="-0.0235 0 -0.0585" rpy="0 0 0"/>
      <geometry><box size="0.04 0.03 0.137"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.0235 0 -0.0585" rpy="0 0 0"/>
      <geometry><box size="0.04 0.03 0.137"/></geometry>
    </visual>
  </link>

  <joint name="right_elbow" type="revolute">
    <parent link="r_upper_arm"/>
    <child link="r_forearm"/>
    <origin xyz="-0.0025 -0.0235 -0.112" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.793" upper="0.262" effort="7.3" velocity="8.17"/>
    <dynamics damping="0.0117" friction="0.09"/>
  </joint>
  <link name="r_forearm">
    <inertial>
      <origin xyz="-0.00233 0.02149 -0.02158" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.00048671" iyy="0.0004737" izz="5.20129e-05" ixy="4.44518e-07" ixz="-3.89938e-05" iyz="1.78017e-05"/>
    </inertial>
    <collision>
      <origin xyz="0 0.0235 -0.015" rpy="0 0 0"/>
      <geometry><box size="0.029 0.04 0.05"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 0.0235 -0.015" rpy="0 0 0"/>
      <geometry><box size="0.029 0.04 0.05"/></geometry>
    </visual>
    <collision>
      <origin xyz="-0.0165 0.0235 -0.0985" rpy="0 0 0"/>
      <geometry><box size="0.003 0.03 0.085"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.0165 0.0235 -0.0985" rpy="0 0 0"/>
      <geometry><box size="0.003 0.03 0.085"/></geometry>
    </visual>
    <collision>
      <origin xyz="-0.0075 0.0235 -0.141" rpy="1.570796 0 0"/>
      <geometry><cylinder radius="0.012" length="0.03"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.0075 0.0235 -0.141" rpy="1.570796 0 0"/>
      <geometry><cylinder radius="0.012" length="0.03"/></geometry>
    </visual>
  </link>

  <joint name="left_hip_yaw" type="revolute">
    <parent link="torso"/>
    <child link="l_pelvis"/>
    <origin xyz="0 0.046375 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.047" upper="1.047" effort="7.3" velocity="8.17"/>
    <dynamics damping="0.0117" friction="0.09"/>
  </joint>
  <link name="l_pelvis">
    <inertial>
      <origin xyz="0.00607 0 -0.01177" rpy="0 0 0"/>
      <mass value="0.03544"/>
      <inertia ixx="8.6471e-06" iyy="2.3016e-05" izz="2.0031e-05" ixy="-5.14219e-11" ixz="7.7686e-07" iyz="-4.28469e-12"/>
    </inertial>
    <collision>
      <origin xyz="0.00477 0 -0.0225" rpy="0 0 0"/>
      <geometry><box size="0.05634 0.03 0.045"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.00477 0 -0.0225" rpy="0 0 0"/>
      <geometry><box size="0.05634 0.03 0.045"/></geometry>
    </visual>
  </link>

  <joint name="left_hip_roll" type="revolute">
    <parent link="l_pelvis"/>
    <child link="l_hip"/>
    <origin xyz="-0.0234 0 -0.04" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.524" upper="0.611" effort="10" velocity="5.76"/>
    <dynamics damping="0.035" friction="0.104"/>
  </joint>
  <link name="l_hip">
    <inertial>
      <origin xyz="-0.00003 0.00127 0" rpy="0 0 0"/>
      <mass value="0.316"/>
      <inertia ixx="0.00014056" iyy="0.00031352" izz="0.00025592" ixy="-9.40289e-06" ixz="-8.3004e-06" iyz="-9.98019e-06"/>
    </inertial>
    <collision>
      <origin xyz="-0.0038 0 -0.015" rpy="0 0 0"/>
      <geometry><box size="0.0844 0.04 0.055"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.0038 0 -0.015" rpy="0 0 0"/>
      <geometry><box size="0.0844 0.04 0.055"/></geometry>
    </visual>
  </link>

  <joint name="left_hip_pitch" type="revolute">
    <parent link="l_hip"/>
    <child link="l_thigh"/>
    <origin xyz="0.0234 0.026 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.571" upper="1.571" effort="10" velocity="5.76"/>
    <dynamics damping="0.035" friction="0.104"/>
  </joint>
  <link name="l_thigh">
    <inertial>
      <origin xyz="0 -0.02429 -0.11005" rpy="0 0 0"/>
      <mass value="0.23438"/>
      <inertia ixx="0.00063049" iyy="0.00057347" izz="9.95869e-05" ixy="4.90485e-07" ixz="8.42027e-07" iyz="2.11597e-05"/>
    </inertial>
    <collision>
      <origin xyz="0 -0.026 -0.0735" rpy="0 0 0"/>
      <geometry><box size="0.04 0.058 0.158"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 -0.026 -0.0735" rpy="0 0 0"/>
      <geometry><box size="0.04 0.058 0.158"/></geometry>
    </visual>
  </link>

  <joint name="left_knee" type="revolute">
    <parent link="l_thigh"/>
    <child link="l_shank"/>
    <origin xyz="0.000001 0 -0.14" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="3.142" effort="10" velocity="5.76"/>
    <dynamics damping="0.035" friction="0.104"/>
  </joint>
  <link name="l_shank">
    <inertial>
      <origin xyz="-0.00342 -0.026 -0.06461" rpy="0 0 0"/>
      <mass value="0.08884"/>
      <inertia ixx="0.00024525" iyy="0.00018746" izz="7.6726e-05" ixy="-1.81674e-10" ixz="6.12782e-06" iyz="-3.56096e-10"/>
    </inertial>
    <collision>
      <origin xyz="0 -0.026 -0.067" rpy="0 0 0"/>
      <geometry><box size="0.03 0.058 0.165"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 -0.026 -0.067" rpy="0 0 0"/>
      <geometry><box size="0.03 0.058 0.165"/></geometry>
    </visual>
  </link>

  <joint name="left_ankle_pitch" type="revolute">
    <parent link="l_shank"/>
    <child link="l_ankle"/>
    <origin xyz="0.000001 0 -0.14" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.571" upper="1.571" effort="10" velocity="5.76"/>
    <dynamics damping="0.035" friction="0.104"/>
  </joint>
  <link name="l_ankle">
    <inertial>
      <origin xyz="-0.02343 -0.02473 0" rpy="0 0 0"/>
      <mass value="0.316"/>
      <inertia ixx="0.00014056" iyy="0.00031352" izz="0.00025592" ixy="-9.40224e-06" ixz="9.97966e-06" iyz="8.29962e-06"/>
    </inertial>
    <collision>
      <origin xyz="-0.0272 -0.026 0.015" rpy="0 0 0"/>
      <geometry><box size="0.0844 0.04 0.055"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.0272 -0.026 0.015" rpy="0 0 0"/>
      <geometry><box size="0.0844 0.04 0.055"/></geometry>
    </visual>
  </link>

  <joint name="left_ankle_roll" type="revolute">
    <parent link="l_ankle"/>
    <child link="l_foot"/>
    <origin xyz="-0.0234 -0.026 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.785" upper="0.785" effort="10" velocity="5.76"/>
    <dynamics damping="0.035" friction="0.104"/>
  </joint>
  <link name="l_foot">
    <inertial>
      <origin xyz="0.05423 0.00448 -0.03639" rpy="0 0 0"/>
      <mass value="0.19177"/>
      <inertia ixx="0.00012743" iyy="0.00049339" izz="0.00058327" ixy="-4.82653e-06" ixz="-2.47384e-05" iyz="1.58947e-06"/>
    </inertial>
    <collision>
      <origin xyz="0.038699 0.005526 -0.0415" rpy="0 0 0"/>
      <geometry><box size="0.155 0.09 0.003"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.038699 0.005526 -0.0415" rpy="0 0 0"/>
      <geometry><box size="0.155 0.09 0.003"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.028149 0.000026 -0.0175" rpy="0 0 0"/>
      <geometry><box size="0.0563 0.03 0.045"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.028149 0.000026 -0.0175" rpy="0 0 0"/>
      <geometry><box size="0.0563 0.03 0.045"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.122499 0.005526 -0.0275" rpy="0 0.785398 0"/>
      <geometry><box size="0.01 0.09 0.01"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.122499 0.005526 -0.0275" rpy="0 0.785398 0"/>
      <geometry><box size="0.01 0.09 0.01"/></geometry>
    </visual>
    <collision>
      <origin xyz="-0.032101 -0.032474 -0.052" rpy="0 0 0"/>
      <geometry><sphere radius="0.008"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.032101 -0.032474 -0.052" rpy="0 0 0"/>
      <geometry><sphere radius="0.008"/></geometry>
    </visual>
    <collision>
      <origin xyz="-0.032101 0.043526 -0.052" rpy="0 0 0"/>
      <geometry><sphere radius="0.008"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.032101 0.043526 -0.052" rpy="0 0 0"/>
      <geometry><sphere radius="0.008"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.109499 -0.032474 -0.052" rpy="0 0 0"/>
      <geometry><sphere radius="0.008"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.109499 -0.032474 -0.052" rpy="0 0 0"/>
      <geometry><sphere radius="0.008"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.109499 0.043526 -0.052" rpy="0 0 0"/>
      <geometry><sphere radius="0.008"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.109499 0.043526 -0.052" rpy="0 0 0"/>
      <geometry><sphere radius="0.008"/></geometry>
    </visual>
  </link>

  <joint name="right_hip_yaw" type="revolute">
    <parent link="torso"/>
    <child link="r_pelvis"/>
    <origin xyz="0 -0.046375 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.047" upper="1.047" effort="7.3" velocity="8.17"/>
    <dynamics damping="0.0117" friction="0.09"/>
  </joint>
  <link name="r_pelvis">
    <inertial>
      <origin xyz="0.00607 0 -0.01177" rpy="0 0 0"/>
      <mass value="0.03544"/>
      <inertia ixx="8.6471e-06" iyy="2.3016e-05" izz="2.0031e-05" ixy="-5.55448e-11" ixz="7.7686e-07" iyz="1.15572e-11"/>
    </inertial>
    <collision>
      <origin xyz="0.00477 0 -0.0225" rpy="0 0 0"/>
      <geometry><box size="0.05634 0.03 0.045"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.00477 0 -0.0225" rpy="0 0 0"/>
      <geometry><box size="0.05634 0.03 0.045"/></geometry>
    </visual>
  </link>

  <joint name="right_hip_roll" type="revolute">
    <parent link="r_pelvis"/>
    <child link="r_hip"/>
    <origin xyz="-0.0234 0 -0.04" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.611" upper="0.524" effort="10" velocity="5.76"/>
    <dynamics damping="0.035" friction="0.104"/>
  </joint>
  <link name="r_hip">
    <inertial>
      <origin xyz="-0.00003 -0.00127 0" rpy="0 0 0"/>
      <mass value="0.316"/>
      <inertia ixx="0.00014056" iyy="0.00031352" izz="0.00025592" ixy="9.4029e-06" ixz="-9.9804e-06" iyz="8.30019e-06"/>
    </inertial>
    <collision>
      <origin xyz="-0.0038 0 -0.015" rpy="0 0 0"/>
      <geometry><box size="0.0844 0.04 0.055"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.0038 0 -0.015" rpy="0 0 0"/>
      <geometry><box size="0.0844 0.04 0.055"/></geometry>
    </visual>
  </link>

  <joint name="right_hip_pitch" type="revolute">
    <parent link="r_hip"/>
    <child link="r_thigh"/>
    <origin xyz="0.0234 -0.026 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.571" upper="1.571" effort="10" velocity="5.76"/>
    <dynamics damping="0.035" friction="0.104"/>
  </joint>
  <link name="r_thigh">
    <inertial>
      <origin xyz="0 0.02429 -0.11005" rpy="0 0 0"/>
      <mass value="0.23438"/>
      <inertia ixx="0.00063049" iyy="0.00057347" izz="9.95869e-05" ixy="4.91049e-07" ixz="-8.37971e-07" iyz="-2.11597e-05"/>
    </inertial>
    <collision>
      <origin xyz="0 0.026 -0.0735" rpy="0 0 0"/>
      <geometry><box size="0.04 0.058 0.158"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 0.026 -0.0735" rpy="0 0 0"/>
      <geometry><box size="0.04 0.058 0.158"/></geometry>
    </visual>
  </link>

  <joint name="right_knee" type="revolute">
    <parent link="r_thigh"/>
    <child link="r_shank"/>
    <origin xyz="0.000001 0 -0.14" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="3.142" effort="10" velocity="5.76"/>
    <dynamics damping="0.035" friction="0.104"/>
  </joint>
  <link name="r_shank">
    <inertial>
      <origin xyz="-0.00342 0.026 -0.06461" rpy="0 0 0"/>
      <mass value="0.08884"/>
      <inertia ixx="0.00024525" iyy="0.00018746" izz="7.6726e-05" ixy="2.26792e-10" ixz="6.12737e-06" iyz="-1.38804e-11"/>
    </inertial>
    <collision>
      <origin xyz="0 0.026 -0.067" rpy="0 0 0"/>
      <geometry><box size="0.03 0.058 0.165"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 0.026 -0.067" rpy="0 0 0"/>
      <geometry><box size="0.03 0.058 0.165"/></geometry>
    </visual>
  </link>

  <joint name="right_ankle_pitch" type="revolute">
    <parent link="r_shank"/>
    <child link="r_ankle"/>
    <origin xyz="0 0 -0.14" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.571" upper="1.571" effort="10" velocity="5.76"/>
    <dynamics damping="0.035" friction="0.104"/>
  </joint>
  <link name="r_ankle">
    <inertial>
      <origin xyz="-0.02343 0.02473 0" rpy="0 0 0"/>
      <mass value="0.316"/>
      <inertia ixx="0.00014056" iyy="0.00031352" izz="0.00025592" ixy="9.40225e-06" ixz="8.30023e-06" iyz="-9.97998e-06"/>
    </inertial>
    <collision>
      <origin xyz="-0.0272 0.026 0.015" rpy="0 0 0"/>
      <geometry><box size="0.0844 0.04 0.055"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.0272 0.026 0.015" rpy="0 0 0"/>
      <geometry><box size="0.0844 0.04 0.055"/></geometry>
    </visual>
  </link>

  <joint name="right_ankle_roll" type="revolute">
    <parent link="r_ankle"/>
    <child link="r_foot"/>
    <origin xyz="-0.0234 0.026 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.785" upper="0.785" effort="10" velocity="5.76"/>
    <dynamics damping="0.035" friction="0.104"/>
  </joint>
  <link name="r_foot">
    <inertial>
      <origin xyz="0.05423 -0.00448 -0.03639" rpy="0 0 0"/>
      <mass value="0.19177"/>
      <inertia ixx="0.00012743" iyy="0.00049339" izz="0.00058327" ixy="4.8264e-06" ixz="-2.47385e-05" iyz="-1.5891e-06"/>
    </inertial>
    <collision>
      <origin xyz="0.038699 -0.005525 -0.0415" rpy="0 0 0"/>
      <geometry><box size="0.155 0.09 0.003"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.038699 -0.005525 -0.0415" rpy="0 0 0"/>
      <geometry><box size="0.155 0.09 0.003"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.028149 -0.000025 -0.0175" rpy="0 0 0"/>
      <geometry><box size="0.0563 0.03 0.045"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.028149 -0.000025 -0.0175" rpy="0 0 0"/>
      <geometry><box size="0.0563 0.03 0.045"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.122499 -0.005525 -0.0275" rpy="0 0.785398 0"/>
      <geometry><box size="0.01 0.09 0.01"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.122499 -0.005525 -0.0275" rpy="0 0.785398 0"/>
      <geometry><box size="0.01 0.09 0.01"/></geometry>
    </visual>
    <collision>
      <origin xyz="-0.032101 0.032475 -0.052" rpy="0 0 0"/>
      <geometry><sphere radius="0.008"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.032101 0.032475 -0.052" rpy="0 0 0"/>
      <geometry><sphere radius="0.008"/></geometry>
    </visual>
    <collision>
      <origin xyz="-0.032101 -0.043525 -0.052" rpy="0 0 0"/>
      <geometry><sphere radius="0.008"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.032101 -0.043525 -0.052" rpy="0 0 0"/>
      <geometry><sphere radius="0.008"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.109499 0.032475 -0.052" rpy="0 0 0"/>
      <geometry><sphere radius="0.008"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.109499 0.032475 -0.052" rpy="0 0 0"/>
      <geometry><sphere radius="0.008"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.109499 -0.043525 -0.052" rpy="0 0 0"/>
      <geometry><sphere radius="0.008"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.109499 -0.043525 -0.052" rpy="0 0 0"/>
      <geometry><sphere radius="0.008"/></geometry>
    </visual>
  </link>

  <!-- ===== fixed frames (no inertia) ===== -->
  <!-- l_sole: sole plane (cleat bottoms, 0.060 m below the ankle axes), below the ankle pitch/roll crossing -->
  <joint name="l_sole_fixed" type="fixed">
    <parent link="l_foot"/>
    <child link="l_sole"/>
    <origin xyz="0.0234 0 -0.06" rpy="0 0 0"/>
  </joint>
  <link name="l_sole"/>
  <!-- r_sole: sole plane (cleat bottoms, 0.060 m below the ankle axes), below the ankle pitch/roll crossing -->
  <joint name="r_sole_fixed" type="fixed">
    <parent link="r_foot"/>
    <child link="r_sole"/>
    <origin xyz="0.0234 0 -0.06" rpy="0 0 0"/>
  </joint>
  <link name="r_sole"/>
  <!-- l_hand: lowest point of the hand cylinder at q=0 (0.153 m from the elbow axis, 0.158 m from the elbow origin) -->
  <joint name="l_hand_fixed" type="fixed">
    <parent link="l_forearm"/>
    <child link="l_hand"/>
    <origin xyz="-0.0075 -0.0235 -0.153" rpy="0 0 0"/>
  </joint>
  <link name="l_hand"/>
  <!-- r_hand: lowest point of the hand cylinder at q=0 (0.153 m from the elbow axis, 0.158 m from the elbow origin) -->
  <joint name="r_hand_fixed" type="fixed">
    <parent link="r_forearm"/>
    <child link="r_hand"/>
    <origin xyz="-0.0075 0.0235 -0.153" rpy="0 0 0"/>
  </joint>
  <link name="r_hand"/>
  <!-- head_top: top face of the head box -->
  <joint name="head_top_fixed" type="fixed">
    <parent link="head"/>
    <child link="head_top"/>
    <origin xyz="0.000027 -0.0235 0.0968" rpy="0 0 0"/>
  </joint>
  <link name="head_top"/>
  <!-- imu: ASSUMED at the Dynamixel/sensor board ("dxlboard") of the CAD, torso-aligned; the facts give no IMU pose -->
  <joint name="imu_fixed" type="fixed">
    <parent link="torso"/>
    <child link="imu"/>
    <origin xyz="0.0044 0 0.1309" rpy="0 0 0"/>
  </joint>
  <link name="imu"/>
</robot>

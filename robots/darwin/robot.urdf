<?xml version="1.0"?>
<!--
  Darwin-OP (ROBOTIS), stock 20-DoF robot (no gripper / wrist), 2.93 kg - upright robot model, written for this project.

  BASE frame = link "torso": origin midway between the two hip-yaw joint origins of the Darwin body frame
  ((-0.005, +-0.037, -0.09355), the HumaRobotics j_pelvis origins), x forward, y left, z up:
  every position here = Darwin body-frame position + (0.005, 0, 0.09355). Joint names = Webots motor names.

  Our convention: every joint origin has rpy="0 0 0" (at q = 0 all link frames are parallel to the torso
  frame and sit on their joint); xyz = world position of the joint minus that of the parent joint at
  q = 0; axis = world axis at q = 0. q = 0: straight legs; arms in the Webots/ROBOTIS-OP zero (upper arm
  45 deg down to the side, forearm pointing forward, elbow axis tilted 45 deg).

  Sources (robots/darwin.md): section 1b "Webots Darwin-op physics" (joint anchors, axes, min/max limits,
  damping/static friction, masses, CoMs, world-aligned inertias, bounding primitives), sections 3-5
  (sole 0.0335 m below the ankle axes, foot plate, forearm tip 0.129 m from the elbow axis), section 6 (MX-28).

  Decisions / simplifications:
   * Joint anchors are the Webots ones: the hip-yaw joints (PelvYL/R) therefore sit on the yaw axis at
     the hip-roll height (z = -0.02865 here), not at the base origin; the hip roll/pitch anchors
     (z = -0.1220 body) are 0.2 mm above the yaw anchor (-0.1222 body) as in the source.
   * Axis components below 2e-4 (Webots numeric noise) set to 0 (< 0.01 deg).
   * Limits: Webots motor min/max. effort = MX-28 stall torque at 12 V 2.5 N m, velocity = no-load
     speed at 12 V 5.8 rad/s (Webots maxVelocity 12.26 rad/s is not used).
   * dynamics: Webots damping 0.002 and static friction 0.025 (simulation values).
   * Inertias: the Webots tensors about the CoM, already world-aligned at q = 0 (= our link frames).
     The torso CoM (-0.050, 0, -0.080 body) is the Webots value; the URDF CAD value differs (facts 1b).
   * Collision geometry: primitives only, the Webots bounding boxes as axis-aligned boxes (their world
     bounding boxes; the torso uses the 4 Webots boxes); head = box over the Webots head capsule's
     bounding box (top z = +0.111 body = 0.2046 here); forearm = box 0.113 x 0.036 x 0.027 rolled 45 deg
     about x (matches the Webots bounding box) + a r = 0.0135 sphere at the tip; foot = plate box
     0.105 x 0.066 x 0.013 whose underside is the sole plane, 0.0335 m below the ankle axes (the Webots
     box underside is 0.5 mm lower, -0.342 body).
   * l_sole / r_sole: on the sole plane directly below the ankle pitch/roll crossing (0, +-0.037).
   * l_hand / r_hand: centre of the forearm end face (0.129 m in front of the elbow along x).
   * imu: ASSUMED at the body-frame origin (where the reference URDFs' simulated IMU sits), torso-aligned.
-->
<robot name="darwin">
  <link name="torso">
    <inertial>
      <origin xyz="-0.045 0 0.01355" rpy="0 0 0"/>
      <mass value="0.9756"/>
      <inertia ixx="0.003108" iyy="0.006379" izz="0.005332" ixy="-0.0002546" ixz="0.002032" iyz="0.0001642"/>
    </inertial>
    <collision>
      <origin xyz="-0.02 0 0.03455" rpy="0 0 0"/>
      <geometry><box size="0.092 0.1 0.058"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.02 0 0.03455" rpy="0 0 0"/>
      <geometry><box size="0.092 0.1 0.058"/></geometry>
    </visual>
    <collision>
      <origin xyz="-0.033 0 0.06455" rpy="0 0 0"/>
      <geometry><box size="0.076 0.114 0.046"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.033 0 0.06455" rpy="0 0 0"/>
      <geometry><box size="0.076 0.114 0.046"/></geometry>
    </visual>
    <collision>
      <origin xyz="-0.022 0 0.08755" rpy="0 0 0"/>
      <geometry><box size="0.082 0.114 0.066"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.022 0 0.08755" rpy="0 0 0"/>
      <geometry><box size="0.082 0.114 0.066"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.033 0 0.05155" rpy="0 0 0"/>
      <geometry><box size="0.016 0.114 0.046"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.033 0 0.05155" rpy="0 0 0"/>
      <geometry><box size="0.016 0.114 0.046"/></geometry>
    </visual>
  </link>

  <joint name="Neck" type="revolute">
    <parent link="torso"/>
    <child link="neck"/>
    <origin xyz="0.005 0 0.14455" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.81" upper="1.81" effort="2.5" velocity="5.8"/>
    <dynamics damping="0.002" friction="0.025"/>
  </joint>
  <link name="neck">
    <inertial>
      <origin xyz="-0.0166 -0.000708 0.0014" rpy="0 0 0"/>
      <mass value="0.02436"/>
      <inertia ixx="1.138e-05" iyy="5.141e-06" izz="8.192e-06" ixy="-2.546e-08" ixz="-1.925e-07" iyz="-5.755e-07"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.009" rpy="0 0 0"/>
      <geometry><box size="0.022 0.044 0.044"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 0 -0.009" rpy="0 0 0"/>
      <geometry><box size="0.022 0.044 0.044"/></geometry>
    </visual>
  </link>

  <joint name="Head" type="revolute">
    <parent link="neck"/>
    <child link="head"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.36" upper="0.94" effort="2.5" velocity="5.8"/>
    <dynamics damping="0.002" friction="0.025"/>
  </joint>
  <link name="head">
    <inertial>
      <origin xyz="0.0185 0.000061 0.0077" rpy="0 0 0"/>
      <mass value="0.15804"/>
      <inertia ixx="0.000129" iyy="0.000124" izz="0.0001046" ixy="5.004e-07" ixz="9.995e-07" iyz="6.101e-07"/>
    </inertial>
    <collision>
      <origin xyz="0.007 0 0.024" rpy="0 0 0"/>
      <geometry><box size="0.072 0.084 0.072"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.007 0 0.024" rpy="0 0 0"/>
      <geometry><box size="0.072 0.084 0.072"/></geometry>
    </visual>
  </link>

  <joint name="ShoulderL" type="revolute">
    <parent link="torso"/>
    <child link="l_shoulder"/>
    <origin xyz="0.005 0.082 0.09355" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14" upper="2.85" effort="2.5" velocity="5.8"/>
    <dynamics damping="0.002" friction="0.025"/>
  </joint>
  <link name="l_shoulder">
    <inertial>
      <origin xyz="0.0126 0.0014 -0.0135" rpy="0 0 0"/>
      <mass value="0.02591"/>
      <inertia ixx="5.477e-06" iyy="9.776e-06" izz="1.051e-05" ixy="-4.519e-07" ixz="3.341e-07" iyz="1.691e-06"/>
    </inertial>
    <collision>
      <origin xyz="0 -0.009 -0.0065" rpy="0 0 0"/>
      <geometry><box size="0.044 0.034 0.035"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 -0.009 -0.0065" rpy="0 0 0"/>
      <geometry><box size="0.044 0.034 0.035"/></geometry>
    </visual>
  </link>

  <joint name="ArmUpperL" type="revolute">
    <parent link="l_shoulder"/>
    <child link="l_upper_arm"/>
    <origin xyz="0 0 -0.016" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-2.25" upper="0.77" effort="2.5" velocity="5.8"/>
    <dynamics damping="0.002" friction="0.025"/>
  </joint>
  <link name="l_upper_arm">
    <inertial>
      <origin xyz="0.000732 0.0261 -0.0252" rpy="0 0 0"/>
      <mass value="0.16838"/>
      <inertia ixx="0.0001134" iyy="8.214e-05" izz="7.798e-05" ixy="-1.912e-06" ixz="6.648e-07" iyz="4.197e-05"/>
    </inertial>
    <collision>
      <origin xyz="0 0.0135 -0.0135" rpy="0 0 0"/>
      <geometry><box size="0.04 0.057 0.057"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 0.0135 -0.0135" rpy="0 0 0"/>
      <geometry><box size="0.04 0.057 0.057"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.0025 0.0425 -0.0425" rpy="0 0 0"/>
      <geometry><box size="0.051 0.051 0.051"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.0025 0.0425 -0.0425" rpy="0 0 0"/>
      <geometry><box size="0.051 0.051 0.051"/></geometry>
    </visual>
  </link>

  <joint name="ArmLowerL" type="revolute">
    <parent link="l_upper_arm"/>
    <child link="l_forearm"/>
    <origin xyz="0.016 0.0424 -0.0424" rpy="0 0 0"/>
    <axis xyz="0 0.7071068 0.7071068"/>
    <limit lower="-1.18" upper="1.63" effort="2.5" velocity="5.8"/>
    <dynamics damping="0.002" friction="0.025"/>
  </joint>
  <link name="l_forearm">
    <inertial>
      <origin xyz="0.0458 0.0143 -0.0049" rpy="0 0 0"/>
      <mass value="0.05929"/>
      <inertia ixx="2.119e-05" iyy="8.641e-05" izz="8.729e-05" ixy="-8.338e-06" ixz="8.38e-07" iyz="5.084e-09"/>
    </inertial>
    <collision>
      <origin xyz="0.0725 0.0166 -0.0061" rpy="0.785398 0 0"/>
      <geometry><box size="0.113 0.036 0.027"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.0725 0.0166 -0.0061" rpy="0.785398 0 0"/>
      <geometry><box size="0.113 0.036 0.027"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.1155 0.0166 -0.0061" rpy="0 0 0"/>
      <geometry><sphere radius="0.0135"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.1155 0.0166 -0.0061" rpy="0 0 0"/>
      <geometry><sphere radius="0.0135"/></geometry>
    </visual>
  </link>

  <joint name="ShoulderR" type="revolute">
    <parent link="torso"/>
    <child link="r_shoulder"/>
    <origin xyz="0.005 -0.082 0.09355" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.14" upper="3.14" effort="2.5" velocity="5.8"/>
    <dynamics damping="0.002" friction="0.025"/>
  </joint>
  <link name="r_shoulder">
    <inertial>
      <origin xyz="0.0102 0.0014 0.0135" rpy="0 0 0"/>
      <mass value="0.02591"/>
      <inertia ixx="5.477e-06" iyy="9.776e-06" izz="1.051e-05" ixy="4.52e-07" ixz="3.342e-07" iyz="-1.691e-06"/>
    </inertial>
    <collision>
      <origin xyz="0 0.009 -0.0065" rpy="0 0 0"/>
      <geometry><box size="0.044 0.034 0.035"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 0.009 -0.0065" rpy="0 0 0"/>
      <geometry><box size="0.044 0.034 0.035"/></geometry>
    </visual>
  </link>

  <joint name="ArmUpperR" type="revolute">
    <parent link="r_shoulder"/>
    <child link="r_upper_arm"/>
    <origin xyz="0 0 -0.016" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.68" upper="2.3" effort="2.5" velocity="5.8"/>
    <dynamics damping="0.002" friction="0.025"/>
  </joint>
  <link name="r_upper_arm">
    <inertial>
      <origin xyz="0.00073 -0.0261 -0.0252" rpy="0 0 0"/>
      <mass value="0.16838"/>
      <inertia ixx="0.0001134" iyy="8.214e-05" izz="7.798e-05" ixy="1.91e-06" ixz="6.624e-07" iyz="-4.197e-05"/>
    </inertial>
    <collision>
      <origin xyz="0 -0.0135 -0.0135" rpy="0 0 0"/>
      <geometry><box size="0.04 0.057 0.057"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 -0.0135 -0.0135" rpy="0 0 0"/>
      <geometry><box size="0.04 0.057 0.057"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.0025 -0.0425 -0.0425" rpy="0 0 0"/>
      <geometry><box size="0.051 0.051 0.051"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.0025 -0.0425 -0.0425" rpy="0 0 0"/>
      <geometry><box size="0.051 0.051 0.051"/></geometry>
    </visual>
  </link>

  <joint name="ArmLowerR" type="revolute">
    <parent link="r_upper_arm"/>
    <child link="r_forearm"/>
    <origin xyz="0.016 -0.0424 -0.0424" rpy="0 0 0"/>
    <axis xyz="0 -0.7071068 0.7071068"/>
    <limit lower="-1.65" upper="1.16" effort="2.5" velocity="5.8"/>
    <dynamics damping="0.002" friction="0.025"/>
  </joint>
  <link name="r_forearm">
    <inertial>
      <origin xyz="0.0458 -0.0143 -0.0049" rpy="0 0 0"/>
      <mass value="0.05929"/>
      <inertia ixx="2.119e-05" iyy="8.641e-05" izz="8.729e-05" ixy="8.34e-06" ixz="8.396e-07" iyz="-5.315e-09"/>
    </inertial>
    <collision>
      <origin xyz="0.0725 -0.0166 -0.0061" rpy="-0.785398 0 0"/>
      <geometry><box size="0.113 0.036 0.027"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.0725 -0.0166 -0.0061" rpy="-0.785398 0 0"/>
      <geometry><box size="0.113 0.036 0.027"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.1155 -0.0166 -0.0061" rpy="0 0 0"/>
      <geometry><sphere radius="0.0135"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.1155 -0.0166 -0.0061" rpy="0 0 0"/>
      <geometry><sphere radius="0.0135"/></geometry>
    </visual>
  </link>

  <joint name="PelvYL" type="revolute">
    <parent link="torso"/>
    <child link="l_pelvis"/>
    <origin xyz="0 0.037 -0.02865" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-0.69" upper="2.5" effort="2.5" velocity="5.8"/>
    <dynamics damping="0.002" friction="0.025"/>
  </joint>
  <link name="l_pelvis">
    <inertial>
      <origin xyz="0.0184 0.0005 0.0002" rpy="0 0 0"/>
      <mass value="0.02707"/>
      <inertia ixx="6.183e-06" iyy="1.502e-05" izz="1.133e-05" ixy="6.885e-12" ixz="-7.334e-07" iyz="6.202e-11"/>
    </inertial>
    <collision>
      <origin xyz="0.001 0 0.0172" rpy="0 0 0"/>
      <geometry><box size="0.05 0.022 0.028"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.001 0 0.0172" rpy="0 0 0"/>
      <geometry><box size="0.05 0.022 0.028"/></geometry>
    </visual>
  </link>

  <joint name="PelvL" type="revolute">
    <parent link="l_pelvis"/>
    <child link="l_hip"/>
    <origin xyz="0 0 0.0002" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-1" upper="0.93" effort="2.5" velocity="5.8"/>
    <dynamics damping="0.002" friction="0.025"/>
  </joint>
  <link name="l_hip">
    <inertial>
      <origin xyz="-0.0182 0.0001 -0.0139" rpy="0 0 0"/>
      <mass value="0.16711"/>
      <inertia ixx="4.188e-05" iyy="0.0001226" izz="0.0001107" ixy="8.115e-07" ixz="-7.162e-06" iyz="7.115e-07"/>
    </inertial>
    <collision>
      <origin xyz="-0.023 0 -0.0105" rpy="0 0 0"/>
      <geometry><box size="0.078 0.036 0.043"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.023 0 -0.0105" rpy="0 0 0"/>
      <geometry><box size="0.078 0.036 0.043"/></geometry>
    </visual>
  </link>

  <joint name="LegUpperL" type="revolute">
    <parent link="l_hip"/>
    <child link="l_thigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.5" upper="1.68" effort="2.5" velocity="5.8"/>
    <dynamics damping="0.002" friction="0.025"/>
  </joint>
  <link name="l_thigh">
    <inertial>
      <origin xyz="0.0007 -0.0003 -0.063" rpy="0 0 0"/>
      <mass value="0.11904"/>
      <inertia ixx="0.0001149" iyy="9.795e-05" izz="3.285e-05" ixy="-2.122e-07" ixz="-1.949e-06" iyz="1.213e-06"/>
    </inertial>
    <collision>
      <origin xyz="0.006 0.0005 -0.058" rpy="0 0 0"/>
      <geometry><box size="0.042 0.053 0.036"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.006 0.0005 -0.058" rpy="0 0 0"/>
      <geometry><box size="0.042 0.053 0.036"/></geometry>
    </visual>
  </link>

  <joint name="LegLowerL" type="revolute">
    <parent link="l_thigh"/>
    <child link="l_shank"/>
    <origin xyz="0 0 -0.093" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.25" upper="0.03" effort="2.5" velocity="5.8"/>
    <dynamics damping="0.002" friction="0.025"/>
  </joint>
  <link name="l_shank">
    <inertial>
      <origin xyz="0.0065 -0.0006 -0.054" rpy="0 0 0"/>
      <mass value="0.07031"/>
      <inertia ixx="0.0001135" iyy="9.337e-05" izz="4.63e-05" ixy="-2.397e-07" ixz="-1.286e-05" iyz="-9.349e-07"/>
    </inertial>
    <collision>
      <origin xyz="-0.0015 0 -0.058" rpy="0 0 0"/>
      <geometry><box size="0.041 0.064 0.034"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.0015 0 -0.058" rpy="0 0 0"/>
      <geometry><box size="0.041 0.064 0.034"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.016 0 -0.02" rpy="0 0 0"/>
      <geometry><box size="0.03 0.062 0.074"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.016 0 -0.02" rpy="0 0 0"/>
      <geometry><box size="0.03 0.062 0.074"/></geometry>
    </visual>
  </link>

  <joint name="AnkleL" type="revolute">
    <parent link="l_shank"/>
    <child link="l_ankle"/>
    <origin xyz="0 0 -0.093" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.39" upper="1.22" effort="2.5" velocity="5.8"/>
    <dynamics damping="0.002" friction="0.025"/>
  </joint>
  <link name="l_ankle">
    <inertial>
      <origin xyz="-0.0185 -0.0002 0.0139" rpy="0 0 0"/>
      <mass value="0.16711"/>
      <inertia ixx="4.187e-05" iyy="0.0001208" izz="0.0001089" ixy="-3.934e-07" ixz="7.078e-06" iyz="-7.976e-07"/>
    </inertial>
    <collision>
      <origin xyz="-0.0205 0 0.01" rpy="0 0 0"/>
      <geometry><box size="0.083 0.036 0.046"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.0205 0 0.01" rpy="0 0 0"/>
      <geometry><box size="0.083 0.036 0.046"/></geometry>
    </visual>
  </link>

  <joint name="FootL" type="revolute">
    <parent link="l_ankle"/>
    <child link="l_foot"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.02" upper="0.6" effort="2.5" velocity="5.8"/>
    <dynamics damping="0.002" friction="0.025"/>
  </joint>
  <link name="l_foot">
    <inertial>
      <origin xyz="-0.0005 0.0095 -0.026" rpy="0 0 0"/>
      <mass value="0.07945"/>
      <inertia ixx="3.584e-05" iyy="6.833e-05" izz="8.789e-05" ixy="2.187e-07" ixz="9.771e-07" iyz="2.533e-06"/>
    </inertial>
    <collision>
      <origin xyz="-0.0015 0.011 -0.027" rpy="0 0 0"/>
      <geometry><box size="0.105 0.066 0.013"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.0015 0.011 -0.027" rpy="0 0 0"/>
      <geometry><box size="0.105 0.066 0.013"/></geometry>
    </visual>
  </link>

  <joint name="PelvYR" type="revolute">
    <parent link="torso"/>
    <child link="r_pelvis"/>
    <origin xyz="0 -0.037 -0.02865" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-2.42" upper="0.66" effort="2.5" velocity="5.8"/>
    <dynamics damping="0.002" friction="0.025"/>
  </joint>
  <link name="r_pelvis">
    <inertial>
      <origin xyz="0.0184 0.0005 0.0002" rpy="0 0 0"/>
      <mass value="0.02707"/>
      <inertia ixx="6.183e-06" iyy="1.502e-05" izz="1.133e-05" ixy="-4.839e-10" ixz="-7.335e-07" iyz="-7.029e-11"/>
    </inertial>
    <collision>
      <origin xyz="0.001 0 0.0172" rpy="0 0 0"/>
      <geometry><box size="0.05 0.022 0.028"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.001 0 0.0172" rpy="0 0 0"/>
      <geometry><box size="0.05 0.022 0.028"/></geometry>
    </visual>
  </link>

  <joint name="PelvR" type="revolute">
    <parent link="r_pelvis"/>
    <child link="r_hip"/>
    <origin xyz="0 0 0.0002" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-1.01" upper="1.01" effort="2.5" velocity="5.8"/>
    <dynamics damping="0.002" friction="0.025"/>
  </joint>
  <link name="r_hip">
    <inertial>
      <origin xyz="-0.0182 -0.0001 -0.0139" rpy="0 0 0"/>
      <mass value="0.16711"/>
      <inertia ixx="4.188e-05" iyy="0.0001226" izz="0.0001107" ixy="-8.159e-07" ixz="-7.164e-06" iyz="-7.118e-07"/>
    </inertial>
    <collision>
      <origin xyz="-0.023 0 -0.0105" rpy="0 0 0"/>
      <geometry><box size="0.078 0.036 0.043"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.023 0 -0.0105" rpy="0 0 0"/>
      <geometry><box size="0.078 0.036 0.043"/></geometry>
    </visual>
  </link>

  <joint name="LegUpperR" type="revolute">
    <parent link="r_hip"/>
    <child link="r_thigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.77" upper="0.45" effort="2.5" velocity="5.8"/>
    <dynamics damping="0.002" friction="0.025"/>
  </joint>
  <link name="r_thigh">
    <inertial>
      <origin xyz="0.0007 0.0003 -0.063" rpy="0 0 0"/>
      <mass value="0.11904"/>
      <inertia ixx="0.0001149" iyy="9.795e-05" izz="3.285e-05" ixy="2.131e-07" ixz="-1.947e-06" iyz="-1.213e-06"/>
    </inertial>
    <collision>
      <origin xyz="0.006 0 -0.058" rpy="0 0 0"/>
      <geometry><box size="0.042 0.054 0.036"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.006 0 -0.058" rpy="0 0 0"/>
      <geometry><box size="0.042 0.054 0.036"/></geometry>
    </visual>
  </link>

  <joint name="LegLowerR" type="revolute">
    <parent link="r_thigh"/>
    <child link="r_shank"/>
    <origin xyz="0 0 -0.093" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.02" upper="2.25" effort="2.5" velocity="5.8"/>
    <dynamics damping="0.002" friction="0.025"/>
  </joint>
  <link name="r_shank">
    <inertial>
      <origin xyz="0.0065 0.0006 -0.054" rpy="0 0 0"/>
      <mass value="0.07031"/>
      <inertia ixx="0.0001135" iyy="9.337e-05" izz="4.63e-05" ixy="2.409e-07" ixz="-1.286e-05" iyz="9.346e-07"/>
    </inertial>
    <collision>
      <origin xyz="-0.001 0 -0.058" rpy="0 0 0"/>
      <geometry><box size="0.042 0.064 0.034"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.001 0 -0.058" rpy="0 0 0"/>
      <geometry><box size="0.042 0.064 0.034"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.016 0 -0.02" rpy="0 0 0"/>
      <geometry><box size="0.03 0.062 0.074"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.016 0 -0.02" rpy="0 0 0"/>
      <geometry><box size="0.03 0.062 0.074"/></geometry>
    </visual>
  </link>

  <joint name="AnkleR" type="revolute">
    <parent link="r_shank"/>
    <child link="r_ankle"/>
    <origin xyz="0 0 -0.093" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.24" upper="1.38" effort="2.5" velocity="5.8"/>
    <dynamics damping="0.002" friction="0.025"/>
  </joint>
  <link name="r_ankle">
    <inertial>
      <origin xyz="-0.0185 0.0002 0.0139" rpy="0 0 0"/>
      <mass value="0.16711"/>
      <inertia ixx="4.187e-05" iyy="0.0001208" izz="0.0001089" ixy="3.89e-07" ixz="7.076e-06" iyz="7.981e-07"/>
    </inertial>
    <collision>
      <origin xyz="-0.0205 0 0.01" rpy="0 0 0"/>
      <geometry><box size="0.083 0.036 0.046"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.0205 0 0.01" rpy="0 0 0"/>
      <geometry><box size="0.083 0.036 0.046"/></geometry>
    </visual>
  </link>

  <joint name="FootR" type="revolute">
    <parent link="r_ankle"/>
    <child link="r_foot"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.68" upper="1.04" effort="2.5" velocity="5.8"/>
    <dynamics damping="0.002" friction="0.025"/>
  </joint>
  <link name="r_foot">
    <inertial>
      <origin xyz="-0.0005 -0.0095 -0.026" rpy="0 0 0"/>
      <mass value="0.07945"/>
      <inertia ixx="3.584e-05" iyy="6.833e-05" izz="8.789e-05" ixy="-2.204e-07" ixz="9.759e-07" iyz="-2.533e-06"/>
    </inertial>
    <collision>
      <origin xyz="-0.0005 -0.011 -0.027" rpy="0 0 0"/>
      <geometry><box size="0.105 0.066 0.013"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.0005 -0.011 -0.027" rpy="0 0 0"/>
      <geometry><box size="0.105 0.066 0.013"/></geometry>
    </visual>
  </link>

  <!-- ===== fixed frames (no inertia) ===== -->
  <!-- l_sole: sole plane, 0.0335 m below the ankle pitch/roll crossing -->
  <joint name="l_sole_fixed" type="fixed">
    <parent link="l_foot"/>
    <child link="l_sole"/>
    <origin xyz="0 0 -0.0335" rpy="0 0 0"/>
  </joint>
  <link name="l_sole"/>
  <!-- r_sole: sole plane, 0.0335 m below the ankle pitch/roll crossing -->
  <joint name="r_sole_fixed" type="fixed">
    <parent link="r_foot"/>
    <child link="r_sole"/>
    <origin xyz="0 0 -0.0335" rpy="0 0 0"/>
  </joint>
  <link name="r_sole"/>
  <!-- l_hand: forearm tip (centre of the end face), 0.129 m in front of the elbow axis at q=0 -->
  <joint name="l_hand_fixed" type="fixed">
    <parent link="l_forearm"/>
    <child link="l_hand"/>
    <origin xyz="0.129 0.0166 -0.0061" rpy="0 0 0"/>
  </joint>
  <link name="l_hand"/>
  <!-- r_hand: forearm tip (centre of the end face), 0.129 m in front of the elbow axis at q=0 -->
  <joint name="r_hand_fixed" type="fixed">
    <parent link="r_forearm"/>
    <child link="r_hand"/>
    <origin xyz="0.129 -0.0166 -0.0061" rpy="0 0 0"/>
  </joint>
  <link name="r_hand"/>
  <!-- head_top: top of the head box (Webots head capsule top, z = +0.111 in the body frame) -->
  <joint name="head_top_fixed" type="fixed">
    <parent link="head"/>
    <child link="head_top"/>
    <origin xyz="0.007 0 0.06" rpy="0 0 0"/>
  </joint>
  <link name="head_top"/>
  <!-- imu: ASSUMED at the body-frame origin (as the IMU plugin of the reference URDFs); torso-aligned -->
  <joint name="imu_fixed" type="fixed">
    <parent link="torso"/>
    <child link="imu"/>
    <origin xyz="0.005 0 0.09355" rpy="0 0 0"/>
  </joint>
  <link name="imu"/>
</robot>

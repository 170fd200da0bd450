<?xml version="1.0"?>
<!--
  dishload_arm7: a position-controlled 7-DOF arm (Kinova-Gen3-like proportions, ~0.90 m reach from the
  shoulder_lift_joint axis to the flange) with a three-fingered gripper and a wrist-mounted depth sensor.

  Kinematics: at q = 0 the arm stands straight up along z of base_link; the seven axes alternate
  z (roll), y (pitch), z, y, z, y, z. Joint offsets along the arm (m): 0.1564, 0.1284, 0.2104, 0.2104,
  0.2084, 0.1059, 0.1059, then 0.0615 to the gripper mount face.
  Limits: velocities 1.39 rad/s (shoulder, elbow) and 1.22 rad/s (wrist); efforts 39 N m and 9 N m.
  wrist_roll_joint is continuous (like the Gen3's infinite-turn joints); the others are revolute.

  Gripper: one actuated joint, gripper_joint (the knuckle of finger 1, 0 = open, 1.1 rad = closed); the
  knuckles of fingers 2 and 3 mimic it 1:1 and every distal joint mimics its own knuckle with multiplier
  0.5, so the configuration vector has 8 entries: the 7 arm joints and gripper_joint.

  Depth sensor: wrist-mounted ("eye in hand") on flange_link, 0.065 m off the tool axis, looking along the
  tool axis (z of flange_link). camera_link follows REP 103 (x forward, y left, z up);
  camera_depth_optical_frame follows REP 105's optical convention (z forward, x right, y down).

  tool_frame: the grasp centre between the fingertips, z along the approach direction.
  Collision geometry: primitives only (cylinders along each link, boxes for fingers and the sensor).
-->
<robot name="dishload_arm7">
  <link name="base_link">
    <collision name="base">
      <origin xyz="0 0 0.0782" rpy="0 0 0"/>
      <geometry><cylinder radius="0.060" length="0.1564"/></geometry>
    </collision>
  </link>

  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0.1564" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.05" upper="3.05" velocity="1.39" effort="39"/>
  </joint>
  <link name="shoulder_link">
    <collision>
      <origin xyz="0 0 0.0642" rpy="0 0 0"/>
      <geometry><cylinder radius="0.055" length="0.1284"/></geometry>
    </collision>
  </link>

  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0 0 0.1284" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.24" upper="2.24" velocity="1.39" effort="39"/>
  </joint>
  <link name="upper_arm_link">
    <collision>
      <origin xyz="0 0 0.1052" rpy="0 0 0"/>
      <geometry><cylinder radius="0.050" length="0.2104"/></geometry>
    </collision>
  </link>

  <joint name="upper_arm_roll_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="elbow_link"/>
    <origin xyz="0 0 0.2104" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.05" upper="3.05" velocity="1.39" effort="39"/>
  </joint>
  <link name="elbow_link">
    <collision>
      <origin xyz="0 0 0.1052" rpy="0 0 0"/>
      <geometry><cylinder radius="0.050" length="0.2104"/></geometry>
    </collision>
  </link>

  <joint name="elbow_joint" type="revolute">
    <parent link="elbow_link"/>
    <child link="forearm_link"/>
    <origin xyz="0 0 0.2104" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.57" upper="2.57" velocity="1.39" effort="39"/>
  </joint>
  <link name="forearm_link">
    <collision>
      <origin xyz="0 0 0.1042" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.2084"/></geometry>
    </collision>
  </link>

  <joint name="forearm_roll_joint" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_link"/>
    <origin xyz="0 0 0.2084" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.05" upper="3.05" velocity="1.22" effort="9"/>
  </joint>
  <link name="wrist_link">
    <collision>
      <origin xyz="0 0 0.05295" rpy="0 0 0"/>
      <geometry><cylinder radius="0.040" length="0.1059"/></geometry>
    </collision>
  </link>

  <joint name="wrist_pitch_joint" type="revolute">
    <parent link="wrist_link"/>
    <child link="hand_link"/>
    <origin xyz="0 0 0.1059" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.09" upper="2.09" velocity="1.22" effort="9"/>
  </joint>
  <link name="hand_link">
    <collision>
      <origin xyz="0 0 0.05295" rpy="0 0 0"/>
      <geometry><cylinder radius="0.040" length="0.1059"/></geometry>
    </collision>
  </link>

  <joint name="wrist_roll_joint" type="continuous">
    <parent link="hand_link"/>
    <child link="flange_link"/>
    <origin xyz="0 0 0.1059" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit velocity="1.22" effort="9"/>
  </joint>
  <link name="flange_link">
    <collision>
      <origin xyz="0 0 0.03075" rpy="0 0 0"/>
      <geometry><cylinder radius="0.040" length="0.0615"/></geometry>
    </collision>
  </link>

  <!-- Depth sensor on the wrist, looking along the tool axis. -->
  <joint name="camera_mount_joint" type="fixed">
    <parent link="flange_link"/>
    <child link="camera_link"/>
    <origin xyz="0 -0.065 0.045" rpy="0 -1.5707963267948966 0"/>
  </joint>
  <link name="camera_link">
    <collision name="camera_housing">
      <origin xyz="-0.012 0 0" rpy="0 0 0"/>
      <geometry><box size="0.025 0.090 0.025"/></geometry>
    </collision>
  </link>
  <joint name="camera_depth_optical_joint" type="fixed">
    <parent link="camera_link"/>
    <child link="camera_depth_optical_frame"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 -1.5707963267948966"/>
  </joint>
  <link name="camera_depth_optical_frame"/>

  <!-- Three-fingered gripper. -->
  <joint name="gripper_mount_joint" type="fixed">
    <parent link="flange_link"/>
    <child link="gripper_base_link"/>
    <origin xyz="0 0 0.0615" rpy="0 0 0"/>
  </joint>
  <link name="gripper_base_link">
    <collision name="palm">
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.06"/></geometry>
    </collision>
  </link>
  <joint name="tool_frame_joint" type="fixed">
    <parent link="gripper_base_link"/>
    <child link="tool_frame"/>
    <origin xyz="0 0 0.14" rpy="0 0 0"/>
  </joint>
  <link name="tool_frame"/>

  <!-- Finger k sits at angle 0, 120, 240 deg about the tool axis, its local x pointing outward;
       a positive knuckle angle closes it (axis -y). -->
  <joint name="gripper_joint" type="revolute">
    <parent link="gripper_base_link"/>
    <child link="finger_1_proximal_link"/>
    <origin xyz="0.03 0 0.06" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.1" velocity="1.0" effort="5"/>
  </joint>
  <link name="finger_1_proximal_link">
    <collision>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry><box size="0.018 0.020 0.050"/></geometry>
    </collision>
  </link>
  <joint name="finger_1_distal_joint" type="revolute">
    <parent link="finger_1_proximal_link"/>
    <child link="finger_1_distal_link"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.55" velocity="0.5" effort="5"/>
    <mimic joint="gripper_joint" multiplier="0.5" offset="0"/>
  </joint>
  <link name="finger_1_distal_link">
    <collision>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <geometry><box size="0.016 0.018 0.040"/></geometry>
    </collision>
  </link>

  <joint name="finger_2_proximal_joint" type="revolute">
    <parent link="gripper_base_link"/>
    <child link="finger_2_proximal_link"/>
    <origin xyz="-0.015 0.025980762113533 0.06" rpy="0 0 2.0943951023931953"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.1" velocity="1.0" effort="5"/>
    <mimic joint="gripper_joint" multiplier="1" offset="0"/>
  </joint>
  <link name="finger_2_proximal_link">
    <collision>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry><box size="0.018 0.020 0.050"/></geometry>
    </collision>
  </link>
  <joint name="finger_2_distal_joint" type="revolute">
    <parent link="finger_2_proximal_link"/>
    <child link="finger_2_distal_link"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.55" velocity="0.5" effort="5"/>
    <mimic joint="finger_2_proximal_joint" multiplier="0.5" offset="0"/>
  </joint>
  <link name="finger_2_distal_link">
    <collision>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <geometry><box size="0.016 0.018 0.040"/></geometry>
    </collision>
  </link>

  <joint name="finger_3_proximal_joint" type="revolute">
    <parent link="gripper_base_link"/>
    <child link="finger_3_proximal_link"/>
    <origin xyz="-0.015 -0.025980762113533 0.06" rpy="0 0 -2.0943951023931953"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.1" velocity="1.0" effort="5"/>
    <mimic joint="gripper_joint" multiplier="1" offset="0"/>
  </joint>
  <link name="finger_3_proximal_link">
    <collision>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry><box size="0.018 0.020 0.050"/></geometry>
    </collision>
  </link>
  <joint name="finger_3_distal_joint" type="revolute">
    <parent link="finger_3_proximal_link"/>
    <child link="finger_3_distal_link"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.55" velocity="0.5" effort="5"/>
    <mimic joint="finger_3_proximal_joint" multiplier="0.5" offset="0"/>
  </joint>
  <link name="finger_3_distal_link">
    <collision>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <geometry><box size="0.016 0.018 0.040"/></geometry>
    </collision>
  </link>
</robot>

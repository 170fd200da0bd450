<?xml version="1.0"?>
<!--
  dishload_arm5: a position-controlled 5-DOF desktop arm (WidowX-250-like proportions, ~0.65 m reach from
  the shoulder axis to tool_frame) with a parallel two-finger gripper and a depth sensor on a fixed mast
  beside the arm.

  Kinematics: waist (z), shoulder (y), elbow (y), wrist_pitch (y), wrist_roll (x). At q = 0 the upper arm
  stands up (with a 0.05 m forward offset at the elbow) and the forearm points forward along x of
  base_link. Limits: waist +-3.1 rad, shoulder [-1.88, 1.99], elbow [-2.15, 1.60], wrist_pitch
  [-1.74, 2.15], wrist_roll +-3.1 rad; velocities ~3 rad/s, efforts 2-10 N m (hobby-servo class).

  Gripper: left_finger_joint is the one actuated gripper joint (prismatic, finger opening per side,
  0.015-0.037 m); right_finger_joint mimics it with multiplier -1 (its axis is +y too, so it moves the
  other way). The configuration vector has 6 entries: the 5 arm joints and left_finger_joint.

  Depth sensor: on a fixed mast 0.35 m to the left of (and 0.10 m behind) the base, 0.80 m up, looking
  down at the workspace in front of the arm (towards ~(0.35, 0, 0.1) in base_link). Its pose depends only
  on the base pose, not on q. camera_link follows REP 103 (x forward, y left, z up);
  camera_depth_optical_frame the optical convention of REP 105 (z forward, x right, y down).

  tool_frame: the grasp centre between the fingertips, x along the approach direction.
  Collision geometry: primitives only.
-->
<robot name="dishload_arm5">
  <link name="base_link">
    <collision name="base">
      <origin xyz="0 0 0.036" rpy="0 0 0"/>
      <geometry><box size="0.14 0.14 0.072"/></geometry>
    </collision>
  </link>

  <joint name="waist_joint" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0.072" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.1" upper="3.1" velocity="3.1" effort="10"/>
  </joint>
  <link name="shoulder_link">
    <collision>
      <origin xyz="0 0 0.019" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.039"/></geometry>
    </collision>
  </link>

  <joint name="shoulder_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0 0 0.039" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.88" upper="1.99" velocity="3.1" effort="10"/>
  </joint>
  <link name="upper_arm_link">
    <collision>
      <origin xyz="0.025 0 0.125" rpy="0 0.19739555984988078 0"/>
      <geometry><box size="0.04 0.05 0.255"/></geometry>
    </collision>
  </link>

  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="0.05 0 0.25" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.15" upper="1.60" velocity="3.1" effort="6"/>
  </joint>
  <link name="forearm_link">
    <collision>
      <origin xyz="0.125 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.022" length="0.25"/></geometry>
    </collision>
  </link>

  <joint name="wrist_pitch_joint" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_link"/>
    <origin xyz="0.25 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.74" upper="2.15" velocity="3.1" effort="3"/>
  </joint>
  <link name="wrist_link">
    <collision>
      <origin xyz="0.0325 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.02" length="0.065"/></geometry>
    </collision>
  </link>

  <joint name="wrist_roll_joint" type="revolute">
    <parent link="wrist_link"/>
    <child link="gripper_base_link"/>
    <origin xyz="0.065 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.1" upper="3.1" velocity="3.1" effort="2"/>
  </joint>
  <link name="gripper_base_link">
    <collision name="palm">
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <geometry><box size="0.04 0.09 0.04"/></geometry>
    </collision>
  </link>
  <joint name="tool_frame_joint" type="fixed">
    <parent link="gripper_base_link"/>
    <child link="tool_frame"/>
    <origin xyz="0.085 0 0" rpy="0 0 0"/>
  </joint>
  <link name="tool_frame"/>

  <joint name="left_finger_joint" type="prismatic">
    <parent link="gripper_base_link"/>
    <child link="left_finger_link"/>
    <origin xyz="0.04 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.015" upper="0.037" velocity="0.1" effort="5"/>
  </joint>
  <link name="left_finger_link">
    <collision>
      <origin xyz="0.03 0.005 0" rpy="0 0 0"/>
      <geometry><box size="0.06 0.01 0.02"/></geometry>
    </collision>
  </link>
  <joint name="right_finger_joint" type="prismatic">
    <parent link="gripper_base_link"/>
    <child link="right_finger_link"/>
    <origin xyz="0.04 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.037" upper="-0.015" velocity="0.1" effort="5"/>
    <mimic joint="left_finger_joint" multiplier="-1" offset="0"/>
  </joint>
  <link name="right_finger_link">
    <collision>
      <origin xyz="0.03 -0.005 0" rpy="0 0 0"/>
      <geometry><box size="0.06 0.01 0.02"/></geometry>
    </collision>
  </link>

  <!-- Sensor mast beside the arm. -->
  <joint name="sensor_mast_joint" type="fixed">
    <parent link="base_link"/>
    <child link="sensor_mast_link"/>
    <origin xyz="-0.10 0.35 0" rpy="0 0 0"/>
  </joint>
  <link name="sensor_mast_link">
    <collision name="mast">
      <origin xyz="0 0 0.39" rpy="0 0 0"/>
      <geometry><cylinder radius="0.015" length="0.78"/></geometry>
    </collision>
    <collision name="foot">
      <origin xyz="0 0 0.005" rpy="0 0 0"/>
      <geometry><box size="0.15 0.15 0.01"/></geometry>
    </collision>
  </link>
  <joint name="camera_mount_joint" type="fixed">
    <parent link="sensor_mast_link"/>
    <child link="camera_link"/>
    <origin xyz="0 0 0.80" rpy="0 0.8870 -0.6610"/>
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
</robot>

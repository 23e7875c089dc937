<?xml version="1.0"?>
<!-- arm.urdf: a fixed-base arm for the cross-check against Pinocchio (tests/pinocchio).
     Bolted to the world (the `world` link) at a turned mount, five revolute joints with
     axes along z, y, x and skewed, turned joint origins, offset and turned inertial
     frames with full tensors, and a gripper on a fixed joint. -->
<robot name="arm">
  <link name="world"/>
  <joint name="mount" type="fixed">
    <origin xyz="0.1 -0.2 0.5" rpy="0.05 -0.1 0.7"/>
    <parent link="world"/>
    <child link="pedestal"/>
  </joint>

  <link name="pedestal">
    <inertial>
      <origin xyz="0 0 0.05"/>
      <mass value="3.0"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.03"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.05"/>
      <geometry><cylinder radius="0.1" length="0.1"/></geometry>
    </collision>
  </link>

  <link name="turret">
    <inertial>
      <origin xyz="0.01 0.01 0.06" rpy="0 0 0.3"/>
      <mass value="2.0"/>
      <inertia ixx="0.006" ixy="0.0003" ixz="-0.0002" iyy="0.0055" iyz="0.0004" izz="0.004"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.06"/>
      <geometry><box size="0.1 0.1 0.12"/></geometry>
    </collision>
  </link>
  <joint name="shoulder_yaw" type="revolute">
    <origin xyz="0 0 0.1"/>
    <parent link="pedestal"/>
    <child link="turret"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0" upper="3.0" effort="100" velocity="5"/>
    <dynamics damping="0.1"/>
  </joint>

  <link name="upper_arm">
    <inertial>
      <origin xyz="0.15 0 0.01" rpy="0.1 0.2 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.002" ixy="0.0004" ixz="0.0003" iyy="0.015" iyz="-0.0002" izz="0.014"/>
    </inertial>
    <collision>
      <origin xyz="0.15 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.035" length="0.3"/></geometry>
    </collision>
  </link>
  <joint name="shoulder_pitch" type="revolute">
    <origin xyz="0 0 0.12" rpy="0.2 0 0.1"/>
    <parent link="turret"/>
    <child link="upper_arm"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="2.0" effort="100" velocity="5"/>
    <dynamics damping="0.1"/>
  </joint>

  <link name="forearm">
    <inertial>
      <origin xyz="0.12 0.005 0" rpy="0 0 -0.2"/>
      <mass value="1.0"/>
      <inertia ixx="0.0012" ixy="-0.0002" ixz="0.0001" iyy="0.008" iyz="0.0001" izz="0.0075"/>
    </inertial>
    <collision>
      <origin xyz="0.12 0 0"/>
      <geometry><box size="0.24 0.05 0.05"/></geometry>
    </collision>
  </link>
  <joint name="elbow" type="revolute">
    <origin xyz="0.3 0 0" rpy="-0.1 0.3 0"/>
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.5" upper="2.5" effort="50" velocity="5"/>
  </joint>

  <link name="wrist">
    <inertial>
      <origin xyz="0.03 0 0.01" rpy="0.3 0.1 0.2"/>
      <mass value="0.5"/>
      <inertia ixx="0.0004" ixy="0.00005" ixz="-0.00003" iyy="0.0005" iyz="0.00004" izz="0.00045"/>
    </inertial>
    <collision>
      <origin xyz="0.03 0 0"/>
      <geometry><sphere radius="0.04"/></geometry>
    </collision>
  </link>
  <joint name="wrist_skew" type="revolute">
    <origin xyz="0.24 0 0" rpy="0 0 0.4"/>
    <parent link="forearm"/>
    <child link="wrist"/>
    <axis xyz="1 2 3"/>
    <limit lower="-2.0" upper="2.0" effort="20" velocity="5"/>
    <dynamics damping="0.02"/>
  </joint>

  <link name="hand">
    <inertial>
      <origin xyz="0.04 0 0" rpy="0 0.1 0.1"/>
      <mass value="0.4"/>
      <inertia ixx="0.0003" ixy="0.00002" ixz="0.00001" iyy="0.0004" iyz="-0.00002" izz="0.00035"/>
    </inertial>
    <collision>
      <origin xyz="0.04 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.03" length="0.06"/></geometry>
    </collision>
  </link>
  <joint name="wrist_roll" type="revolute">
    <origin xyz="0.06 0 0" rpy="0.5 0 0"/>
    <parent link="wrist"/>
    <child link="hand"/>
    <axis xyz="0 -1 1"/>
    <limit lower="-3.0" upper="3.0" effort="10" velocity="5"/>
  </joint>

  <link name="gripper">
    <inertial>
      <origin xyz="0.02 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.00015" iyz="0" izz="0.00015"/>
    </inertial>
    <collision>
      <origin xyz="0.02 0 0"/>
      <geometry><box size="0.04 0.08 0.02"/></geometry>
    </collision>
  </link>
  <joint name="gripper_mount" type="fixed">
    <origin xyz="0.08 0 0" rpy="0 0 0.3"/>
    <parent link="hand"/>
    <child link="gripper"/>
  </joint>
</robot>

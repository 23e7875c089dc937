<?xml version="1.0"?>
<!-- tree.urdf: a floating tree for the cross-check against Pinocchio (tests/pinocchio).
     A torso with three branches and six moving joints: axes along x, y, z and skewed,
     joint origins turned by roll, pitch and yaw, inertial frames offset and turned, full
     inertia tensors, sphere, box and cylinder contact shapes. The `imu` link has no mass:
     its fixed joint merges it into the torso. `visor` has a mass on a fixed joint: it
     stays a link of its own. -->
<robot name="tree">
  <link name="torso">
    <inertial>
      <origin xyz="0.02 -0.01 0.05" rpy="0.1 -0.2 0.3"/>
      <mass value="4.0"/>
      <inertia ixx="0.060" ixy="0.004" ixz="-0.003" iyy="0.080" iyz="0.002" izz="0.050"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.05" rpy="0 0 0.2"/>
      <geometry><box size="0.30 0.20 0.40"/></geometry>
    </collision>
  </link>

  <link name="imu">
    <collision>
      <geometry><sphere radius="0.02"/></geometry>
    </collision>
  </link>
  <joint name="imu_mount" type="fixed">
    <origin xyz="0 0.05 0.2" rpy="0 0 1.0"/>
    <parent link="torso"/>
    <child link="imu"/>
  </joint>

  <!-- left branch: a hip about x, a knee about a skewed axis -->
  <link name="thigh_l">
    <inertial>
      <origin xyz="0 0.01 -0.15" rpy="0.05 0 -0.1"/>
      <mass value="1.2"/>
      <inertia ixx="0.012" ixy="0.0005" ixz="0.0003" iyy="0.011" iyz="-0.0004" izz="0.002"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.15"/>
      <geometry><cylinder radius="0.04" length="0.30"/></geometry>
    </collision>
  </link>
  <joint name="hip_l" type="revolute">
    <origin xyz="0 0.12 -0.2" rpy="0.3 0 0"/>
    <parent link="torso"/>
    <child link="thigh_l"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.5" upper="1.5" effort="50" velocity="10"/>
    <dynamics damping="0.05"/>
  </joint>

  <link name="shank_l">
    <inertial>
      <origin xyz="0.01 0 -0.12" rpy="0 0.2 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.007" ixy="-0.0003" ixz="0.0002" iyy="0.0065" iyz="0.0001" izz="0.001"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.25"/>
      <geometry><sphere radius="0.04"/></geometry>
    </collision>
  </link>
  <joint name="knee_l" type="revolute">
    <origin xyz="0 0 -0.3" rpy="0 0.2 -0.1"/>
    <parent link="thigh_l"/>
    <child link="shank_l"/>
    <axis xyz="1 2 3"/>
    <limit lower="-2.0" upper="2.0" effort="50" velocity="10"/>
  </joint>

  <!-- right branch: a hip about y, a knee about z without limits -->
  <link name="thigh_r">
    <inertial>
      <origin xyz="0 -0.01 -0.14" rpy="-0.05 0.1 0"/>
      <mass value="1.1"/>
      <inertia ixx="0.011" ixy="-0.0004" ixz="0.0002" iyy="0.012" iyz="0.0003" izz="0.0025"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.15" rpy="0 0.1 0"/>
      <geometry><box size="0.06 0.06 0.30"/></geometry>
    </collision>
  </link>
  <joint name="hip_r" type="revolute">
    <origin xyz="0 -0.12 -0.2" rpy="-0.2 0.1 0.3"/>
    <parent link="torso"/>
    <child link="thigh_r"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="50" velocity="10"/>
  </joint>

  <link name="shank_r">
    <inertial>
      <origin xyz="0 0.01 -0.1" rpy="0.1 0.1 0.1"/>
      <mass value="0.7"/>
      <inertia ixx="0.006" ixy="0.0002" ixz="-0.0002" iyy="0.0058" iyz="0.0001" izz="0.0012"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.2"/>
      <geometry><cylinder radius="0.03" length="0.25"/></geometry>
    </collision>
  </link>
  <joint name="knee_r" type="continuous">
    <origin xyz="0 0 -0.3" rpy="0.1 0 0"/>
    <parent link="thigh_r"/>
    <child link="shank_r"/>
    <axis xyz="0 0 1"/>
    <dynamics damping="0.02"/>
  </joint>

  <!-- upper branch: a neck about a skewed axis, a head that slides along z, a visor -->
  <link name="neck">
    <inertial>
      <origin xyz="0 0 0.04" rpy="0 0 0.4"/>
      <mass value="0.5"/>
      <inertia ixx="0.0008" ixy="0.0001" ixz="0.00005" iyy="0.0009" iyz="-0.00005" izz="0.0006"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.04"/>
      <geometry><cylinder radius="0.03" length="0.08"/></geometry>
    </collision>
  </link>
  <joint name="neck_turn" type="revolute">
    <origin xyz="0 0 0.25" rpy="0 -0.1 0.5"/>
    <parent link="torso"/>
    <child link="neck"/>
    <axis xyz="-1 0.5 2"/>
    <limit lower="-1.0" upper="1.0" effort="10" velocity="5"/>
    <dynamics damping="0.01"/>
  </joint>

  <link name="head">
    <inertial>
      <origin xyz="0.01 0 0.06" rpy="0.2 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.004" ixy="0.0002" ixz="-0.0001" iyy="0.0045" iyz="0.0002" izz="0.0035"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.06"/>
      <geometry><sphere radius="0.08"/></geometry>
    </collision>
  </link>
  <joint name="head_lift" type="prismatic">
    <origin xyz="0 0 0.08" rpy="0.1 0.1 0"/>
    <parent link="neck"/>
    <child link="head"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.05" upper="0.05" effort="20" velocity="1"/>
  </joint>

  <link name="visor">
    <inertial>
      <origin xyz="0.02 0 0" rpy="0 0.3 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.0002" ixy="0.00001" ixz="0.00002" iyy="0.0001" iyz="0.00001" izz="0.00015"/>
    </inertial>
    <collision>
      <geometry><box size="0.02 0.12 0.04"/></geometry>
    </collision>
  </link>
  <joint name="visor_mount" type="fixed">
    <origin xyz="0.07 0 0.07" rpy="0 0.2 0"/>
    <parent link="head"/>
    <child link="visor"/>
  </joint>
</robot>

<?xml version="1.0"?>
<!-- monopod.urdf: a planar one-legged hopper. A body, a hip, a thigh, a knee, a shank,
     an ankle and a flat foot; every joint turns about y, and the masses lie in the x-z
     plane, so started in that plane it stays there. -->
<robot name="monopod">
  <link name="body">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="5.0"/>
      <inertia ixx="0.06" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.04"/>
    </inertial>
    <collision>
      <geometry><box size="0.3 0.2 0.2"/></geometry>
    </collision>
  </link>

  <link name="thigh">
    <inertial>
      <origin xyz="0 0 -0.2"/>
      <mass value="1.0"/>
      <inertia ixx="0.014" ixy="0" ixz="0" iyy="0.014" iyz="0" izz="0.0008"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.2"/>
      <geometry><capsule radius="0.04" length="0.32"/></geometry>
    </collision>
  </link>
  <joint name="hip" type="revolute">
    <origin xyz="0 0 -0.1"/>
    <parent link="body"/>
    <child link="thigh"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.2" upper="1.2" effort="80" velocity="15"/>
    <dynamics damping="0.05"/>
  </joint>

  <link name="shank">
    <inertial>
      <origin xyz="0 0 -0.2"/>
      <mass value="0.8"/>
      <inertia ixx="0.011" ixy="0" ixz="0" iyy="0.011" iyz="0" izz="0.0005"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.2"/>
      <geometry><capsule radius="0.03" length="0.3"/></geometry>
    </collision>
  </link>
  <joint name="knee" type="revolute">
    <origin xyz="0 0 -0.4"/>
    <parent link="thigh"/>
    <child link="shank"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.4" upper="0" effort="80" velocity="15"/>
    <dynamics damping="0.05"/>
  </joint>

  <link name="foot">
    <inertial>
      <origin xyz="0.04 0 -0.02"/>
      <mass value="0.6"/>
      <inertia ixx="0.0006" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.003"/>
    </inertial>
    <collision>
      <origin xyz="0.04 0 -0.02"/>
      <geometry><box size="0.24 0.1 0.04"/></geometry>
    </collision>
  </link>
  <joint name="ankle" type="revolute">
    <origin xyz="0 0 -0.4"/>
    <parent link="shank"/>
    <child link="foot"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.8" upper="0.8" effort="40" velocity="15"/>
    <dynamics damping="0.05"/>
  </joint>
</robot>

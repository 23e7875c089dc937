<robot name="arm">
  <link name="base">
    <inertial><mass value="one"/></inertial>
  </link>
  <joint name="elbow" type="revolute">
    <parent link="base"/>
    <child link="hand"/>
    <axis xyz="0 0 0"/>
  </joint>
</robot>

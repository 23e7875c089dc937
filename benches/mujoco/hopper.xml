<!--
  egc's built-in hopper (robots/hopper.egraph) written as a MuJoCo model, to time egc's
  simulator against MuJoCo on the same robot. compare.py checks that it is the same
  robot: driven by the same torques from the same state, its motion agrees with
  `egc simulate` to 1e-8.

  - Masses as in robots/hopper.egraph; each link a solid cylinder, so the inertia is
    thesis eq. E.1: across = m (3 r^2 + l^2) / 12, along the axis = m r^2 / 2.
  - Link frames sit at the joint above (L0's at its centre of mass), axes along -z.
  - Joints turn about y, with the hopper's armature; its `damping` is a limit damper
    (egc's limits are springs outside the range), so MuJoCo's viscous damping is 0.
  - The classic RK4 step at egc's dt, gravity 9.8 m/s^2, the top of the robot at 2.7 m.
  - Links collide only with the floor, which compare.py adds for the contact runs.
-->
<mujoco model="hopper">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.001" integrator="RK4" gravity="0 0 -9.8"/>
  <default>
    <geom type="cylinder" contype="1" conaffinity="0"/>
    <joint type="hinge" axis="0 1 0"/>
    <motor ctrllimited="false"/>
  </default>
  <worldbody>
    <body name="L0" pos="0 0 2.575">
      <freejoint name="root"/>
      <inertial pos="0 0 0" mass="2.75" diaginertia="0.025065104166666668 0.025065104166666668 0.021484375"/>
      <geom name="L0" size="0.125 0.125"/>
      <body name="L1" pos="0 0 -0.125">
        <joint name="J1" range="-1.5707963267948966 0" armature="0.0016"/>
        <inertial pos="0 0 -0.35" mass="2.1" diaginertia="0.08706249999999999 0.08706249999999999 0.0026250000000000006"/>
        <geom name="L1" size="0.05 0.35" pos="0 0 -0.35"/>
        <body name="L2" pos="0 0 -0.7">
          <joint name="J2" range="0.20943951023931953 2.4085543677521746" armature="0.000441" ref="0"/>
          <inertial pos="0 0 -0.35" mass="2.1" diaginertia="0.08706249999999999 0.08706249999999999 0.0026250000000000006"/>
          <geom name="L2" size="0.05 0.35" pos="0 0 -0.35"/>
          <body name="L3" pos="0 0 -0.7">
            <joint name="J3" range="-2.6179938779914944 0" armature="0.000441"/>
            <inertial pos="0 0 -0.2" mass="1.2" diaginertia="0.016750000000000004 0.016750000000000004 0.0015"/>
            <geom name="L3" size="0.05 0.2" pos="0 0 -0.2"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="u1" joint="J1"/>
    <motor name="u2" joint="J2"/>
    <motor name="u3" joint="J3"/>
  </actuator>
</mujoco>

<!-- The planar 3-link arm of planar3.urdf as a MuJoCo model (MJCF), for scenarios that name
     their arm by [robot] mjcf = ...: the same bodies, inertias (by their principal axes: each
     link a slender rod along its +z), dampings and motors (ctrlrange, N m). Written from
     armctl robot planar3.urdf with its mjcf option at 1e-3 s, with the motors' ranges added. Apache-2.0. -->
<mujoco model="planar3">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="0.001" integrator="RK4" gravity="0 0 -9.81"><flag contact="disable"/></option>
  <worldbody>
    <body name="link1" pos="0 0 0">
      <joint name="joint1" type="hinge" axis="1 0 0" damping="2" limited="false"/>
      <inertial pos="0 0 0.18" quat="0.70710678118654757 0 -0.70710678118654746 0" mass="8" diaginertia="0.006 0.12 0.12"/>
      <body name="link2" pos="0 0 0.4">
        <joint name="joint2" type="hinge" axis="1 0 0" damping="1" limited="false"/>
        <inertial pos="0 0 0.15" quat="0.70710678118654757 0 -0.70710678118654746 0" mass="4" diaginertia="0.00225 0.045 0.045"/>
        <body name="link3" pos="0 0 0.35">
          <joint name="joint3" type="hinge" axis="1 0 0" damping="0.5" limited="false"/>
          <inertial pos="0 0 0.1" quat="0.70710678118654757 0 -0.70710678118654746 0" mass="1.5" diaginertia="0.00045 0.009 0.009"/>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor joint="joint1" gear="1" ctrllimited="true" ctrlrange="-120 120"/>
    <motor joint="joint2" gear="1" ctrllimited="true" ctrlrange="-40 40"/>
    <motor joint="joint3" gear="1" ctrllimited="true" ctrlrange="-10 10"/>
  </actuator>
</mujoco>

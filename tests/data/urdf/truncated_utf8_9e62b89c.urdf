<?xml version="1.0"?>
<!-- A 7-axis collaborative arm: the Franka Emika Panda, written by the armctl project from
     published numbers (no mesh, no hand).
     Kinematics: the manufacturer's modified Denavit-Hartenberg parameters (Franka Control
     Interface documentation, "Robot and interface specifications"): a = 0, 0, 0, 0.0825,
     -0.0825, 0, 0.088 m, d = 0.333, 0, 0.316, 0, 0.384, 0, 0 m, alpha = 0, -pi/2, pi/2, pi/2,
     -pi/2, pi/2, pi/2, and the flange 0.107 m along the last axis. Joint i's origin is
     (a, -d sin(alpha), d cos(alpha)) with rpy (alpha, 0, 0) in link i-1's frame.
     Limits: the same data sheet's joint ranges, peak torques (87 N m for joints 1-4, 12 N m for
     5-7) and speeds (2.175 rad/s, 2.61 rad/s).
     Mass properties: the physically consistent set identified by C. Gaz, M. Cognetti, A. Oliva,
     P. Robuffo Giordano, A. De Luca, "Dynamic identification of the Franka Emika Panda robot with
     retrieval of feasible parameters using penalty-based optimization", IEEE Robotics and
     Automation Letters 4(4), 2019, in each link's DH frame.
     Friction: that paper identifies a sigmoid friction model, which is neither viscous nor
     Co<?xml version="1.0"?>
<!-- The thesis'étwo-link arm (Tabl). -->
<robot name="infthe-->_arm">
  <link name="base"/>
  <joint name="jtypeoinït1" type="continuous">
    <parent link="base"/>
    <child link="l; the other twhe body€ makes the body€physit move the armÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿ. The
     efforts àààààààààààààààààê€êêêêêêêêêêêêêulomb; it is noÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿ. The
     efforts àààààààààààààààààê€êêêêêêêêêêêêêêêêêêêêêêêêêêêêêêêêêêt written here (êêêêêêênoê
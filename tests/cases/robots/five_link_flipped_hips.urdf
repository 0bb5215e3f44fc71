<?xml version="1.0"?>
<!--
  five_link_flipped_hips.urdf: specs/robots/five_link_walker.urdf with both
  hip joints turned by pi about y (rpy="0 pi 0"), so that the thighs point
  up at zero. The original: planar five-link biped with point feet and the RABBIT
  parameters (torso, two femurs, two tibias; four actuated joints: two hips,
  two knees). Our own model for the humanoidc project; see
  specs/robots/README.md (licence) and docs/robots.md (assumptions).

  Mass parameters (given; inertia about the link's own CoM, about the pitch axis):
    link    mass     iyy         length   CoM
    torso   20 kg    2.22 kg m2  0.625 m  0.200 m above the hip
    femur   6.8 kg   1.08 kg m2  0.400 m  0.163 m above the knee (its lower joint)
    tibia   3.2 kg   0.93 kg m2  0.400 m  0.128 m above the foot (its lower joint)
  Total mass 40 kg; height with straight legs 0.8 m (hip) + 0.625 m (torso) = 1.425 m.

  Planar model: the motion is in the x-z plane, rotations about y. The base
  kind (planar x, z, pitch) is chosen in the .gait spec; the root link is the
  torso. The given inertias are about y (iyy); ixx = izz = 0 because the model
  never rotates about x or z. Such a degenerate planar inertia is only
  positive semi-definite and violates the triangle inequality
  (ixx + izz < iyy); it is meant for planar models only.
  The given inertias are larger than a uniform slender rod of the same mass
  and length would have (m l^2 / 12 = 0.043 kg m2 for the tibia); we keep the
  given values as they are.

  Frames: world z up, x forward, y left. The torso frame origin is the hip
  point. Both legs attach at the same hip point (y offset 0): the legs are
  coincident in the plane, named l_ and r_ only to pair them. In the zero
  configuration the torso is upright, both legs hang straight below the hip
  and every link frame is aligned with the world frame.

  Joint signs (axis 0 1 0): a positive angle rotates the child about +y, which
  moves a downward-pointing limb toward -x (backward).
    hip  = thigh angle relative to the torso, 0 with the thigh hanging straight
           below an upright torso, positive = thigh swings backward; -1.5..1.5 rad.
    knee = flexion, 0 with the leg straight, positive = the shank swings
           backward relative to the thigh (as a human knee); 0..1.5 rad.
  Actuator limits (all four joints): |torque| <= 100 Nm, |speed| <= 10 rad/s.
-->
<robot name="five_link_walker">
  <!-- torso: 20 kg, CoM 0.2 m above the hip on the torso axis, iyy 2.22 kg m^2 about the CoM. -->
  <link name="torso">
    <inertial>
      <origin xyz="0 0 0.2" rpy="0 0 0"/>
      <mass value="20"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="2.22" iyz="0" izz="0"/>
    </inertial>
  </link>

  <!-- left leg -->
  <!-- l_femur: frame at the hip; 6.8 kg, CoM 0.163 m above the knee = 0.237 m below the hip, iyy 1.08 kg m^2. -->
  <link name="l_femur">
    <inertial>
      <origin xyz="0 0 -0.237" rpy="0 0 0"/>
      <mass value="6.8"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="1.08" iyz="0" izz="0"/>
    </inertial>
  </link>
  <!-- l_tibia: frame at the knee; 3.2 kg, CoM 0.128 m above the foot = 0.272 m below the knee, iyy 0.93 kg m^2. -->
  <link name="l_tibia">
    <inertial>
      <origin xyz="0 0 -0.272" rpy="0 0 0"/>
      <mass value="3.2"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0.93" iyz="0" izz="0"/>
    </inertial>
  </link>
  <!-- l_foot: massless point foot at the tibia tip. -->
  <link name="l_foot"/>
  <joint name="l_hip" type="revolute">
    <parent link="torso"/>
    <child link="l_femur"/>
    <origin xyz="0 0 0" rpy="0 3.14159265358979 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="100" velocity="10"/>
  </joint>
  <joint name="l_knee" type="revolute">
    <parent link="l_femur"/>
    <child link="l_tibia"/>
    <origin xyz="0 0 -0.4" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.5" effort="100" velocity="10"/>
  </joint>
  <joint name="l_foot_joint" type="fixed">
    <parent link="l_tibia"/>
    <child link="l_foot"/>
    <origin xyz="0 0 -0.4" rpy="0 0 0"/>
  </joint>

  <!-- right leg: identical, attached at the same hip point (y offset 0). -->
  <link name="r_femur">
    <inertial>
      <origin xyz="0 0 -0.237" rpy="0 0 0"/>
      <mass value="6.8"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="1.08" iyz="0" izz="0"/>
    </inertial>
  </link>
  <link name="r_tibia">
    <inertial>
      <origin xyz="0 0 -0.272" rpy="0 0 0"/>
      <mass value="3.2"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0.93" iyz="0" izz="0"/>
    </inertial>
  </link>
  <link name="r_foot"/>
  <joint name="r_hip" type="revolute">
    <parent link="torso"/>
    <child link="r_femur"/>
    <origin xyz="0 0 0" rpy="0 3.14159265358979 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="100" velocity="10"/>
  </joint>
  <joint name="r_knee" type="revolute">
    <parent link="r_femur"/>
    <child link="r_tibia"/>
    <origin xyz="0 0 -0.4" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.5" effort="100" velocity="10"/>
  </joint>
  <joint name="r_foot_joint" type="fixed">
    <parent link="r_tibia"/>
    <child link="r_foot"/>
    <origin xyz="0 0 -0.4" rpy="0 0 0"/>
  </joint>
</robot>

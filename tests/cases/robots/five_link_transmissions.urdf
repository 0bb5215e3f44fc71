<?xml version="1.0"?>
<!--
  five_link_transmissions.urdf: specs/robots/five_link_walker.urdf (our own
  model, MIT OR Apache-2.0: specs/robots/README.md) with a <transmission>
  on each of its four joints, as another lab's URDF of the same machine
  might carry them: a 50:1 reduction and a rotor inertia of 3.32e-4 kg m^2,
  so that each joint's reflected inertia G^2 J_rotor is 50^2 * 3.32e-4 =
  0.83 kg m^2. Each transmission writes the reduction in another of the
  conventions the importer reads (docs/robots.md): Drake's
  <drake:gear_ratio> (l_hip), ROS transmission_interface's
  <mechanicalReduction> under <actuator> (r_hip) and under <joint>
  (l_knee), and the older pr2_mechanism_model form directly under
  <transmission> (r_knee). The rotor inertia is Drake's
  <drake:rotor_inertia> under <actuator>, the one URDF convention for it.
  Used by the compiler's tests (check_cases, lower_nlp).
-->
<robot name="five_link_walker" xmlns:drake="http://drake.mit.edu">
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
    <origin xyz="0 0 0" rpy="0 0 0"/>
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
    <origin xyz="0 0 0" rpy="0 0 0"/>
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

  <transmission name="l_hip_trans">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="l_hip"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="l_hip_motor">
      <drake:gear_ratio value="50"/>
      <drake:rotor_inertia value="3.32e-4"/>
    </actuator>
  </transmission>
  <transmission name="r_hip_trans">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="r_hip"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="r_hip_motor">
      <mechanicalReduction>50</mechanicalReduction>
      <drake:rotor_inertia value="3.32e-4"/>
    </actuator>
  </transmission>
  <transmission name="l_knee_trans">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="l_knee">
      <mechanicalReduction>50</mechanicalReduction>
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="l_knee_motor"><drake:rotor_inertia value="3.32e-4"/></actuator>
  </transmission>
  <transmission name="r_knee_trans" type="pr2_mechanism_model/SimpleTransmission">
    <actuator name="r_knee_motor"><drake:rotor_inertia value="3.32e-4"/></actuator>
    <joint name="r_knee"/>
    <mechanicalReduction>50</mechanicalReduction>
  </transmission>
</robot>

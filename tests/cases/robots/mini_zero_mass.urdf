<?xml version="1.0"?>
<!-- Test robot for humanoidc checker cases (MIT OR Apache-2.0, written for this repository): mini.urdf with a massless right shank and foot. -->
<robot name="mini">
  <link name="pelvis"><inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="l_thigh"><inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="l_shank"><inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="l_foot"><inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="r_thigh"><inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="r_shank"><inertial><mass value="0"/><origin xyz="0 0 0"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <link name="r_foot"><inertial><mass value="0"/><origin xyz="0 0 0"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <link name="torso"><inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="l_hip_x" type="revolute"><parent link="pelvis"/><child link="l_thigh"/><origin xyz="0 0.05 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-0.5" upper="0.5" effort="20" velocity="8"/></joint>
  <joint name="l_knee" type="revolute"><parent link="l_thigh"/><child link="l_shank"/><origin xyz="0 0 -0.2" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="0" upper="2" effort="20" velocity="8"/></joint>
  <joint name="l_ankle" type="fixed"><parent link="l_shank"/><child link="l_foot"/><origin xyz="0 0 -0.2" rpy="0 0 0"/></joint>
  <joint name="r_hip_x" type="revolute"><parent link="pelvis"/><child link="r_thigh"/><origin xyz="0 -0.05 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-0.5" upper="0.5" effort="20" velocity="8"/></joint>
  <joint name="r_knee" type="revolute"><parent link="r_thigh"/><child link="r_shank"/><origin xyz="0 0 -0.2" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="0" upper="2" effort="20" velocity="8"/></joint>
  <joint name="r_ankle" type="fixed"><parent link="r_shank"/><child link="r_foot"/><origin xyz="0 0 -0.2" rpy="0 0 0"/></joint>
  <joint name="waist_z" type="revolute"><parent link="pelvis"/><child link="torso"/><origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="20" velocity="8"/></joint>
</robot>

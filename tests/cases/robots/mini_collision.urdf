<?xml version="1.0"?>
<!-- Test robot for humanoidc checker cases (MIT OR Apache-2.0, written for this repository): mini.urdf with collision geometry of every kind on the legs. -->
<robot name="mini">
  <link name="pelvis"><inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial><collision><geometry><box size="0.1 0.2 0.1"/></geometry></collision></link>
  <link name="l_thigh"><inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial><collision><origin xyz="0 0 -0.1"/><geometry><cylinder radius="0.03" length="0.2"/></geometry></collision></link>
  <link name="l_shank"><inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial><collision><origin xyz="0 0 -0.1" rpy="0 0 0"/><geometry><capsule radius="0.025" length="0.15"/></geometry></collision></link>
  <link name="l_foot"><inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial><collision><origin xyz="0 0 -0.01"/><geometry><box size="0.1 0.06 0.02"/></geometry></collision></link>
  <link name="r_thigh"><inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial><collision><geometry><mesh filename="package://mini/thigh.stl"/></geometry></collision></link>
  <link name="r_shank"><inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial><collision><origin xyz="0 0 -0.1" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.02" length="0.1"/></geometry></collision><collision><origin xyz="0 0 -0.2"/><geometry><sphere radius="0.04"/></geometry></collision></link>
  <link name="r_foot"><inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="torso"><inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="l_hip_x" type="revolute"><parent link="pelvis"/><child link="l_thigh"/><origin xyz="0 0.05 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-0.5" upper="0.5" effort="20" velocity="8"/></joint>
  <joint name="l_knee" type="revolute"><parent link="l_thigh"/><child link="l_shank"/><origin xyz="0 0 -0.2" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="0" upper="2" effort="20" velocity="8"/></joint>
  <joint name="l_ankle" type="fixed"><parent link="l_shank"/><child link="l_foot"/><origin xyz="0 0 -0.2" rpy="0 0 0"/></joint>
  <joint name="r_hip_x" type="revolute"><parent link="pelvis"/><child link="r_thigh"/><origin xyz="0 -0.05 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-0.5" upper="0.5" effort="20" velocity="8"/></joint>
  <joint name="r_knee" type="revolute"><parent link="r_thigh"/><child link="r_shank"/><origin xyz="0 0 -0.2" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="0" upper="2" effort="20" velocity="8"/></joint>
  <joint name="r_ankle" type="fixed"><parent link="r_shank"/><child link="r_foot"/><origin xyz="0 0 -0.2" rpy="0 0 0"/></joint>
  <joint name="waist_z" type="revolute"><parent link="pelvis"/><child link="torso"/><origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="20" velocity="8"/></joint>
</robot>

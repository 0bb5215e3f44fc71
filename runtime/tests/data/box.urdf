<?xml version="1.0"?>
<!-- A 1 kg box, 0.2 x 0.2 x 0.1 m, uniform density: ixx = iyy = m (a^2 + c^2) / 12, izz = m (a^2 + b^2) / 12. Written for humanoid-runtime's tests (MIT OR Apache-2.0, as the repository). -->
<robot name="box">
  <link name="box">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0041667" ixy="0" ixz="0" iyy="0.0041667" iyz="0" izz="0.0066667"/>
    </inertial>
  </link>
</robot>

<?xml version="1.0"?>
<!-- Deliberately malformed URDF for a checker case. -->
<robot name="broken">
  <link name="pelvis">
</robot>

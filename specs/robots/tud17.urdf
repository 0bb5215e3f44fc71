<?xml version="1.0"?>
<!--
  tud17.urdf: the 17-joint humanoid of Buss, Hardt, Kiener, Sobotka, Stelzer,
  von Stryk, Wollherr, "Towards an autonomous, humanoid, and dynamically
  walking robot", Humanoids 2003 (Sect. 2, 2.2 and Appendix A).

  This is OUR OWN model, built from the paper's description for the humanoidc
  project (see specs/robots/README.md for its licence and docs/robots.md for
  the assumptions). It is not the authors' data: the paper gives the
  kinematic structure, the height (80 cm), the mass (about 12 kg, without
  batteries and main board) and the motors (20 W, 42 V), but no link
  dimensions or masses, so those below are our estimates.

  Frames: world z up, x forward, y left. In the zero configuration the robot
  stands upright with straight vertical legs and flat feet, and every link
  frame is aligned with the world frame. Left parts are at +y (prefix l_),
  right parts at -y (prefix r_); both sides use the same joint axes.

  Heights in the zero configuration (sole bottom = ground = 0):
    ankle roll axis 0.040 m, ankle pitch axis 0.065 m, knee 0.215 m,
    hip pitch 0.365 m, hip roll/yaw point (pelvis origin) 0.410 m,
    waist 0.470 m, shoulders 0.650 m, head frame 0.680 m, head top 0.800 m.
  Hip roll and yaw axes meet at the hip point; the hip pitch axis is 45 mm
  below it on the yaw axis; the ankle pitch axis is 25 mm above the ankle roll
  axis (the paper places ankle flexion higher than abduction).

  Masses and inertias (paper Sect. 2.2): each link is split into geometric
  primitives (boxes, cylinders, ellipsoids) of uniform density, each
  primitive's inertia is taken about its own centre and the link's inertia
  about the link CoM follows from the parallel-axis theorem. Primitives may
  overlap in space; only their mass distribution matters here. The comment
  above each link lists its primitives.

  Motor-gear unit (one type for all 17 joints, like the paper's identical
  joint modules, Appendix A): modelled as a cylinder r 15 mm, h 100 mm,
  0.35 kg, on the joint axis, carried by the joint's parent link (the paper's
  base plate) while the lever arm belongs to the child. Assumed motor data
  (Maxon-like 20 W DC motor, 42 V winding, planetary gear):
    armature resistance R = 4.0 ohm, torque constant K = 0.0385 Nm/A,
    gear ratio G = 150, supply 42 V, current limit 3 A (LMD18200 H-bridge),
    gear efficiency 0.7.
  Joint limits from these: effort = 0.7 * K * 3 A * G = 12.1 Nm -> 12 Nm;
  velocity: no-load joint speed 42 V / K / G = 7.27 rad/s -> 6.5 rad/s.
  Roll (x) and yaw (z) limits are symmetric about zero so that left and
  right limits agree under the mirror map (roll and yaw change sign).
-->
<robot name="tud17">
  <!-- pelvis: root link (floating base); frame midway between the hip points, 0.41 m above the ground.
       Primitives (uniform density; centre in the link frame; I about the primitive centre):
       - hip plate: box 80 x 160 x 8 mm (x*y*z), aluminium 2700 kg/m^3, m 0.27648 kg, centre (0 0 0.02),
         I = diag(0.000591299 0.000148931 0.00073728) kg m^2
       - l_hip_x motor-gear unit: cylinder r 15 mm, h 100 mm, axis x, m 0.35 kg, centre (-0.065 0.05 0),
         I = diag(3.9375e-05 0.000311354 0.000311354) kg m^2
       - r_hip_x motor-gear unit: cylinder r 15 mm, h 100 mm, axis x, m 0.35 kg, centre (-0.065 -0.05 0),
         I = diag(3.9375e-05 0.000311354 0.000311354) kg m^2
       - waist_z motor-gear unit: cylinder r 15 mm, h 100 mm, axis z, m 0.35 kg, centre (0 0 0.01),
         I = diag(0.000311354 0.000311354 3.9375e-05) kg m^2
       - three motion-control boards (0.17 kg each, paper App. A): box 30 x 100 x 80 mm (x*y*z), m 0.51 kg, centre (-0.06 0 0.04),
         I = diag(0.000697 0.00031025 0.00046325) kg m^2
       Sum: m 1.83648 kg, CoM (-0.041438 0 0.016025) m; inertia about the CoM by the parallel-axis theorem:
       ixx 0.00391839 iyy 0.0035233 izz 0.00525268 ixy 0 ixz 4.49717e-06 iyz 0 kg m^2. -->
  <link name="pelvis">
    <inertial>
      <origin xyz="-0.041438 0 0.016025" rpy="0 0 0"/>
      <mass value="1.83648"/>
      <inertia ixx="0.00391839" ixy="0" ixz="4.49717e-06" iyy="0.0035233" iyz="0" izz="0.00525268"/>
    </inertial>
  </link>
  <!-- l_hip_x_link: frame at the left hip point (hip roll and yaw axes).
       Primitives (uniform density; centre in the link frame; I about the primitive centre):
       - hip_z motor-gear unit: cylinder r 15 mm, h 100 mm, axis z, m 0.35 kg, centre (0 0 0),
         I = diag(0.000311354 0.000311354 3.9375e-05) kg m^2
       - hip bracket: box 50 x 40 x 20 mm (x*y*z), m 0.05 kg, centre (0 0 -0.02),
         I = diag(8.33333e-06 1.20833e-05 1.70833e-05) kg m^2
       Sum: m 0.4 kg, CoM (0 0 -0.0025) m; inertia about the CoM by the parallel-axis theorem:
       ixx 0.000337188 iyy 0.000340938 izz 5.64583e-05 ixy 0 ixz 0 iyz 0 kg m^2. -->
  <link name="l_hip_x_link">
    <inertial>
      <origin xyz="0 0 -0.0025" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.000337188" ixy="0" ixz="0" iyy="0.000340938" iyz="0" izz="5.64583e-05"/>
    </inertial>
  </link>
  <!-- l_hip_z_link: frame at the left hip point.
       Primitives (uniform density; centre in the link frame; I about the primitive centre):
       - hip_y motor-gear unit: cylinder r 15 mm, h 100 mm, axis y, m 0.35 kg, centre (0 0 -0.045),
         I = diag(0.000311354 3.9375e-05 0.000311354) kg m^2
       - hip bracket: box 40 x 60 x 20 mm (x*y*z), m 0.05 kg, centre (0 0 -0.025),
         I = diag(1.66667e-05 8.33333e-06 2.16667e-05) kg m^2
       Sum: m 0.4 kg, CoM (0 0 -0.0425) m; inertia about the CoM by the parallel-axis theorem:
       ixx 0.000345521 iyy 6.52083e-05 izz 0.000333021 ixy 0 ixz 0 iyz 0 kg m^2. -->
  <link name="l_hip_z_link">
    <inertial>
      <origin xyz="0 0 -0.0425" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.000345521" ixy="0" ixz="0" iyy="6.52083e-05" iyz="0" izz="0.000333021"/>
    </inertial>
  </link>
  <!-- l_thigh: frame on the hip pitch axis, 0.045 m below the hip point.
       Primitives (uniform density; centre in the link frame; I about the primitive centre):
       - outer steel profile 15x3 mm: box 15 x 3 x 150 mm (x*y*z), steel 7850 kg/m^3, m 0.0529875 kg, centre (0 0.022 -0.075),
         I = diag(9.93913e-05 0.000100345 1.03326e-06) kg m^2
       - inner steel profile 15x3 mm: box 15 x 3 x 150 mm (x*y*z), steel 7850 kg/m^3, m 0.0529875 kg, centre (0 -0.022 -0.075),
         I = diag(9.93913e-05 0.000100345 1.03326e-06) kg m^2
       - lever arm and flange: box 40 x 50 x 20 mm (x*y*z), m 0.05 kg, centre (0 0 -0.01),
         I = diag(1.20833e-05 8.33333e-06 1.70833e-05) kg m^2
       - knee motor-gear unit: cylinder r 15 mm, h 100 mm, axis y, m 0.35 kg, centre (0 0 -0.15),
         I = diag(0.000311354 3.9375e-05 0.000311354) kg m^2
       Sum: m 0.505975 kg, CoM (0 0 -0.120457) m; inertia about the CoM by the parallel-axis theorem:
       ixx 0.00170801 iyy 0.00138289 izz 0.000381796 ixy 0 ixz 0 iyz 0 kg m^2. -->
  <link name="l_thigh">
    <inertial>
      <origin xyz="0 0 -0.120457" rpy="0 0 0"/>
      <mass value="0.505975"/>
      <inertia ixx="0.00170801" ixy="0" ixz="0" iyy="0.00138289" iyz="0" izz="0.000381796"/>
    </inertial>
  </link>
  <!-- l_shank: frame on the knee axis.
       Primitives (uniform density; centre in the link frame; I about the primitive centre):
       - outer steel profile 15x3 mm: box 15 x 3 x 150 mm (x*y*z), steel 7850 kg/m^3, m 0.0529875 kg, centre (0 0.022 -0.075),
         I = diag(9.93913e-05 0.000100345 1.03326e-06) kg m^2
       - inner steel profile 15x3 mm: box 15 x 3 x 150 mm (x*y*z), steel 7850 kg/m^3, m 0.0529875 kg, centre (0 -0.022 -0.075),
         I = diag(9.93913e-05 0.000100345 1.03326e-06) kg m^2
       - lever arm and flange: box 40 x 50 x 20 mm (x*y*z), m 0.05 kg, centre (0 0 -0.01),
         I = diag(1.20833e-05 8.33333e-06 1.70833e-05) kg m^2
       - ankle_y motor-gear unit: cylinder r 15 mm, h 100 mm, axis y, m 0.35 kg, centre (0 0 -0.15),
         I = diag(0.000311354 3.9375e-05 0.000311354) kg m^2
       Sum: m 0.505975 kg, CoM (0 0 -0.120457) m; inertia about the CoM by the parallel-axis theorem:
       ixx 0.00170801 iyy 0.00138289 izz 0.000381796 ixy 0 ixz 0 iyz 0 kg m^2. -->
  <link name="l_shank">
    <inertial>
      <origin xyz="0 0 -0.120457" rpy="0 0 0"/>
      <mass value="0.505975"/>
      <inertia ixx="0.00170801" ixy="0" ixz="0" iyy="0.00138289" iyz="0" izz="0.000381796"/>
    </inertial>
  </link>
  <!-- l_ankle_link: frame on the ankle pitch axis.
       Primitives (uniform density; centre in the link frame; I about the primitive centre):
       - ankle_x motor-gear unit: cylinder r 15 mm, h 100 mm, axis x, m 0.35 kg, centre (0 0 -0.025),
         I = diag(3.9375e-05 0.000311354 0.000311354) kg m^2
       - ankle bracket: box 40 x 50 x 30 mm (x*y*z), m 0.05 kg, centre (0 0 -0.0125),
         I = diag(1.41667e-05 1.04167e-05 1.70833e-05) kg m^2
       Sum: m 0.4 kg, CoM (0 0 -0.0234375) m; inertia about the CoM by the parallel-axis theorem:
       ixx 6.03776e-05 iyy 0.000328607 izz 0.000328438 ixy 0 ixz 0 iyz 0 kg m^2. -->
  <link name="l_ankle_link">
    <inertial>
      <origin xyz="0 0 -0.0234375" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="6.03776e-05" ixy="0" ixz="0" iyy="0.000328607" iyz="0" izz="0.000328438"/>
    </inertial>
  </link>
  <!-- l_foot: frame on the ankle roll axis, 0.04 m above the sole; sole 0.16 x 0.09 m (l_x x l_y) centred below it.
       Primitives (uniform density; centre in the link frame; I about the primitive centre):
       - sole plate: box 160 x 90 x 6 mm (x*y*z), aluminium 2700 kg/m^3, m 0.23328 kg, centre (0 0 -0.037),
         I = diag(0.000158164 0.000498364 0.000655128) kg m^2
       - foot upright bracket: box 40 x 50 x 30 mm (x*y*z), m 0.05 kg, centre (0 0 -0.015),
         I = diag(1.41667e-05 1.04167e-05 1.70833e-05) kg m^2
       Sum: m 0.28328 kg, CoM (0 0 -0.0331169) m; inertia about the CoM by the parallel-axis theorem:
       ixx 0.000192259 iyy 0.000528709 izz 0.000672211 ixy 0 ixz 0 iyz 0 kg m^2. -->
  <link name="l_foot">
    <inertial>
      <origin xyz="0 0 -0.0331169" rpy="0 0 0"/>
      <mass value="0.28328"/>
      <inertia ixx="0.000192259" ixy="0" ixz="0" iyy="0.000528709" iyz="0" izz="0.000672211"/>
    </inertial>
  </link>
  <!-- l_sole: centre of the sole's bottom surface, z = ground when standing: massless frame link. -->
  <link name="l_sole"/>
  <!-- hip roll; positive rotates the leg about +x (left leg outward, right leg inward) -->
  <joint name="l_hip_x" type="revolute">
    <parent link="pelvis"/>
    <child link="l_hip_x_link"/>
    <origin xyz="0 0.05 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="12" velocity="6.5"/>
  </joint>
  <!-- hip yaw -->
  <joint name="l_hip_z" type="revolute">
    <parent link="l_hip_x_link"/>
    <child link="l_hip_z_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8" upper="0.8" effort="12" velocity="6.5"/>
  </joint>
  <!-- hip pitch; positive swings the leg backward (extension), negative forward (flexion) -->
  <joint name="l_hip_y" type="revolute">
    <parent link="l_hip_z_link"/>
    <child link="l_thigh"/>
    <origin xyz="0 0 -0.045" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="0.8" effort="12" velocity="6.5"/>
  </joint>
  <!-- knee; positive = flexion (the shank swings backward), 0 = straight leg -->
  <joint name="l_knee" type="revolute">
    <parent link="l_thigh"/>
    <child link="l_shank"/>
    <origin xyz="0 0 -0.15" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.2" effort="12" velocity="6.5"/>
  </joint>
  <!-- ankle pitch; positive turns the toe down -->
  <joint name="l_ankle_y" type="revolute">
    <parent link="l_shank"/>
    <child link="l_ankle_link"/>
    <origin xyz="0 0 -0.15" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.9" upper="0.9" effort="12" velocity="6.5"/>
  </joint>
  <!-- ankle roll -->
  <joint name="l_ankle_x" type="revolute">
    <parent link="l_ankle_link"/>
    <child link="l_foot"/>
    <origin xyz="0 0 -0.025" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="12" velocity="6.5"/>
  </joint>
  <!-- sole frame: centre of the sole's bottom surface -->
  <joint name="l_sole_joint" type="fixed">
    <parent link="l_foot"/>
    <child link="l_sole"/>
    <origin xyz="0 0 -0.04" rpy="0 0 0"/>
  </joint>
  <!-- r_hip_x_link: frame at the right hip point (hip roll and yaw axes).
       Primitives (uniform density; centre in the link frame; I about the primitive centre):
       - hip_z motor-gear unit: cylinder r 15 mm, h 100 mm, axis z, m 0.35 kg, centre (0 0 0),
         I = diag(0.000311354 0.000311354 3.9375e-05) kg m^2
       - hip bracket: box 50 x 40 x 20 mm (x*y*z), m 0.05 kg, centre (0 0 -0.02),
         I = diag(8.33333e-06 1.20833e-05 1.70833e-05) kg m^2
       Sum: m 0.4 kg, CoM (0 0 -0.0025) m; inertia about the CoM by the parallel-axis theorem:
       ixx 0.000337188 iyy 0.000340938 izz 5.64583e-05 ixy 0 ixz 0 iyz 0 kg m^2. -->
  <link name="r_hip_x_link">
    <inertial>
      <origin xyz="0 0 -0.0025" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.000337188" ixy="0" ixz="0" iyy="0.000340938" iyz="0" izz="5.64583e-05"/>
    </inertial>
  </link>
  <!-- r_hip_z_link: frame at the right hip point.
       Primitives (uniform density; centre in the link frame; I about the primitive centre):
       - hip_y motor-gear unit: cylinder r 15 mm, h 100 mm, axis y, m 0.35 kg, centre (0 0 -0.045),
         I = diag(0.000311354 3.9375e-05 0.000311354) kg m^2
       - hip bracket: box 40 x 60 x 20 mm (x*y*z), m 0.05 kg, centre (0 0 -0.025),
         I = diag(1.66667e-05 8.33333e-06 2.16667e-05) kg m^2
       Sum: m 0.4 kg, CoM (0 0 -0.0425) m; inertia about the CoM by the parallel-axis theorem:
       ixx 0.000345521 iyy 6.52083e-05 izz 0.000333021 ixy 0 ixz 0 iyz 0 kg m^2. -->
  <link name="r_hip_z_link">
    <inertial>
      <origin xyz="0 0 -0.0425" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.000345521" ixy="0" ixz="0" iyy="6.52083e-05" iyz="0" izz="0.000333021"/>
    </inertial>
  </link>
  <!-- r_thigh: frame on the hip pitch axis, 0.045 m below the hip point.
       Primitives (uniform density; centre in the link frame; I about the primitive centre):
       - outer steel profile 15x3 mm: box 15 x 3 x 150 mm (x*y*z), steel 7850 kg/m^3, m 0.0529875 kg, centre (0 -0.022 -0.075),
         I = diag(9.93913e-05 0.000100345 1.03326e-06) kg m^2
       - inner steel profile 15x3 mm: box 15 x 3 x 150 mm (x*y*z), steel 7850 kg/m^3, m 0.0529875 kg, centre (0 0.022 -0.075),
         I = diag(9.93913e-05 0.000100345 1.03326e-06) kg m^2
       - lever arm and flange: box 40 x 50 x 20 mm (x*y*z), m 0.05 kg, centre (0 0 -0.01),
         I = diag(1.20833e-05 8.33333e-06 1.70833e-05) kg m^2
       - knee motor-gear unit: cylinder r 15 mm, h 100 mm, axis y, m 0.35 kg, centre (0 0 -0.15),
         I = diag(0.000311354 3.9375e-05 0.000311354) kg m^2
       Sum: m 0.505975 kg, CoM (0 0 -0.120457) m; inertia about the CoM by the parallel-axis theorem:
       ixx 0.00170801 iyy 0.00138289 izz 0.000381796 ixy 0 ixz 0 iyz 0 kg m^2. -->
  <link name="r_thigh">
    <inertial>
      <origin xyz="0 0 -0.120457" rpy="0 0 0"/>
      <mass value="0.505975"/>
      <inertia ixx="0.00170801" ixy="0" ixz="0" iyy="0.00138289" iyz="0" izz="0.000381796"/>
    </inertial>
  </link>
  <!-- r_shank: frame on the knee axis.
       Primitives (uniform density; centre in the link frame; I about the primitive centre):
       - outer steel profile 15x3 mm: box 15 x 3 x 150 mm (x*y*z), steel 7850 kg/m^3, m 0.0529875 kg, centre (0 -0.022 -0.075),
         I = diag(9.93913e-05 0.000100345 1.03326e-06) kg m^2
       - inner steel profile 15x3 mm: box 15 x 3 x 150 mm (x*y*z), steel 7850 kg/m^3, m 0.0529875 kg, centre (0 0.022 -0.075),
         I = diag(9.93913e-05 0.000100345 1.03326e-06) kg m^2
       - lever arm and flange: box 40 x 50 x 20 mm (x*y*z), m 0.05 kg, centre (0 0 -0.01),
         I = diag(1.20833e-05 8.33333e-06 1.70833e-05) kg m^2
       - ankle_y motor-gear unit: cylinder r 15 mm, h 100 mm, axis y, m 0.35 kg, centre (0 0 -0.15),
         I = diag(0.000311354 3.9375e-05 0.000311354) kg m^2
       Sum: m 0.505975 kg, CoM (0 0 -0.120457) m; inertia about the CoM by the parallel-axis theorem:
       ixx 0.00170801 iyy 0.00138289 izz 0.000381796 ixy 0 ixz 0 iyz 0 kg m^2. -->
  <link name="r_shank">
    <inertial>
      <origin xyz="0 0 -0.120457" rpy="0 0 0"/>
      <mass value="0.505975"/>
      <inertia ixx="0.00170801" ixy="0" ixz="0" iyy="0.00138289" iyz="0" izz="0.000381796"/>
    </inertial>
  </link>
  <!-- r_ankle_link: frame on the ankle pitch axis.
       Primitives (uniform density; centre in the link frame; I about the primitive centre):
       - ankle_x motor-gear unit: cylinder r 15 mm, h 100 mm, axis x, m 0.35 kg, centre (0 0 -0.025),
         I = diag(3.9375e-05 0.000311354 0.000311354) kg m^2
       - ankle bracket: box 40 x 50 x 30 mm (x*y*z), m 0.05 kg, centre (0 0 -0.0125),
         I = diag(1.41667e-05 1.04167e-05 1.70833e-05) kg m^2
       Sum: m 0.4 kg, CoM (0 0 -0.0234375) m; inertia about the CoM by the parallel-axis theorem:
       ixx 6.03776e-05 iyy 0.000328607 izz 0.000328438 ixy 0 ixz 0 iyz 0 kg m^2. -->
  <link name="r_ankle_link">
    <inertial>
      <origin xyz="0 0 -0.0234375" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="6.03776e-05" ixy="0" ixz="0" iyy="0.000328607" iyz="0" izz="0.000328438"/>
    </inertial>
  </link>
  <!-- r_foot: frame on the ankle roll axis, 0.04 m above the sole; sole 0.16 x 0.09 m (l_x x l_y) centred below it.
       Primitives (uniform density; centre in the link frame; I about the primitive centre):
       - sole plate: box 160 x 90 x 6 mm (x*y*z), aluminium 2700 kg/m^3, m 0.23328 kg, centre (0 0 -0.037),
         I = diag(0.000158164 0.000498364 0.000655128) kg m^2
       - foot upright bracket: box 40 x 50 x 30 mm (x*y*z), m 0.05 kg, centre (0 0 -0.015),
         I = diag(1.41667e-05 1.04167e-05 1.70833e-05) kg m^2
       Sum: m 0.28328 kg, CoM (0 0 -0.0331169) m; inertia about the CoM by the parallel-axis theorem:
       ixx 0.000192259 iyy 0.000528709 izz 0.000672211 ixy 0 ixz 0 iyz 0 kg m^2. -->
  <link name="r_foot">
    <inertial>
      <origin xyz="0 0 -0.0331169" rpy="0 0 0"/>
      <mass value="0.28328"/>
      <inertia ixx="0.000192259" ixy="0" ixz="0" iyy="0.000528709" iyz="0" izz="0.000672211"/>
    </inertial>
  </link>
  <!-- r_sole: centre of the sole's bottom surface, z = ground when standing: massless frame link. -->
  <link name="r_sole"/>
  <!-- hip roll; positive rotates the leg about +x (left leg outward, right leg inward) -->
  <joint name="r_hip_x" type="revolute">
    <parent link="pelvis"/>
    <child link="r_hip_x_link"/>
    <origin xyz="0 -0.05 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="12" velocity="6.5"/>
  </joint>
  <!-- hip yaw -->
  <joint name="r_hip_z" type="revolute">
    <parent link="r_hip_x_link"/>
    <child link="r_hip_z_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8" upper="0.8" effort="12" velocity="6.5"/>
  </joint>
  <!-- hip pitch; positive swings the leg backward (extension), negative forward (flexion) -->
  <joint name="r_hip_y" type="revolute">
    <parent link="r_hip_z_link"/>
    <child link="r_thigh"/>
    <origin xyz="0 0 -0.045" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="0.8" effort="12" velocity="6.5"/>
  </joint>
  <!-- knee; positive = flexion (the shank swings backward), 0 = straight leg -->
  <joint name="r_knee" type="revolute">
    <parent link="r_thigh"/>
    <child link="r_shank"/>
    <origin xyz="0 0 -0.15" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.2" effort="12" velocity="6.5"/>
  </joint>
  <!-- ankle pitch; positive turns the toe down -->
  <joint name="r_ankle_y" type="revolute">
    <parent link="r_shank"/>
    <child link="r_ankle_link"/>
    <origin xyz="0 0 -0.15" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.9" upper="0.9" effort="12" velocity="6.5"/>
  </joint>
  <!-- ankle roll -->
  <joint name="r_ankle_x" type="revolute">
    <parent link="r_ankle_link"/>
    <child link="r_foot"/>
    <origin xyz="0 0 -0.025" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="12" velocity="6.5"/>
  </joint>
  <!-- sole frame: centre of the sole's bottom surface -->
  <joint name="r_sole_joint" type="fixed">
    <parent link="r_foot"/>
    <child link="r_sole"/>
    <origin xyz="0 0 -0.04" rpy="0 0 0"/>
  </joint>
  <!-- torso: upper body; frame on the waist axis, 0.06 m above the pelvis origin.
       Primitives (uniform density; centre in the link frame; I about the primitive centre):
       - upper-body frame (steel profiles, plates), wiring, covers: box 100 x 180 x 190 mm (x*y*z), m 2.56 kg, centre (0 0 0.105),
         I = diag(0.0146133 0.00983467 0.00904533) kg m^2
       - l_shoulder_y motor-gear unit: cylinder r 15 mm, h 100 mm, axis y, m 0.35 kg, centre (0 0.07 0.18),
         I = diag(0.000311354 3.9375e-05 0.000311354) kg m^2
       - r_shoulder_y motor-gear unit: cylinder r 15 mm, h 100 mm, axis y, m 0.35 kg, centre (0 -0.07 0.18),
         I = diag(0.000311354 3.9375e-05 0.000311354) kg m^2
       - two motion-control boards (0.17 kg each): box 30 x 100 x 80 mm (x*y*z), m 0.34 kg, centre (-0.065 0 0.1),
         I = diag(0.000464667 0.000206833 0.000308833) kg m^2
       Sum: m 3.6 kg, CoM (-0.00613889 0 0.119111) m; inertia about the CoM by the parallel-axis theorem:
       ixx 0.0223599 iyy 0.0146502 izz 0.0147077 ixy 0 ixz -0.000422356 iyz 0 kg m^2. -->
  <link name="torso">
    <inertial>
      <origin xyz="-0.00613889 0 0.119111" rpy="0 0 0"/>
      <mass value="3.6"/>
      <inertia ixx="0.0223599" ixy="0" ixz="-0.000422356" iyy="0.0146502" iyz="0" izz="0.0147077"/>
    </inertial>
  </link>
  <!-- waist yaw -->
  <joint name="waist_z" type="revolute">
    <parent link="pelvis"/>
    <child link="torso"/>
    <origin xyz="0 0 0.06" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="12" velocity="6.5"/>
  </joint>
  <!-- head: frame at the neck, 0.21 m above the waist origin; the head is fixed (paper Sect. 2).
       Primitives (uniform density; centre in the link frame; I about the primitive centre):
       - head shell: ellipsoid semi-axes 45 x 50 x 60 mm, m 0.3 kg, centre (0 0 0.06),
         I = diag(0.000366 0.0003375 0.0002715) kg m^2
       Sum: m 0.3 kg, CoM (0 0 0.06) m; inertia about the CoM by the parallel-axis theorem:
       ixx 0.000366 iyy 0.0003375 izz 0.0002715 ixy 0 ixz 0 iyz 0 kg m^2. -->
  <link name="head">
    <inertial>
      <origin xyz="0 0 0.06" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.000366" ixy="0" ixz="0" iyy="0.0003375" iyz="0" izz="0.0002715"/>
    </inertial>
  </link>
  <joint name="head_fixed" type="fixed">
    <parent link="torso"/>
    <child link="head"/>
    <origin xyz="0 0 0.21" rpy="0 0 0"/>
  </joint>
  <!-- l_shoulder_link: frame on the left shoulder pitch axis.
       Primitives (uniform density; centre in the link frame; I about the primitive centre):
       - shoulder_x motor-gear unit: cylinder r 15 mm, h 100 mm, axis x, m 0.35 kg, centre (0 0.03 0),
         I = diag(3.9375e-05 0.000311354 0.000311354) kg m^2
       - shoulder bracket: box 40 x 30 x 40 mm (x*y*z), m 0.05 kg, centre (0 0.015 0),
         I = diag(1.04167e-05 1.33333e-05 1.04167e-05) kg m^2
       Sum: m 0.4 kg, CoM (0 0.028125 0) m; inertia about the CoM by the parallel-axis theorem:
       ixx 5.96354e-05 iyy 0.000324688 izz 0.000331615 ixy 0 ixz 0 iyz 0 kg m^2. -->
  <link name="l_shoulder_link">
    <inertial>
      <origin xyz="0 0.028125 0" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="5.96354e-05" ixy="0" ixz="0" iyy="0.000324688" iyz="0" izz="0.000331615"/>
    </inertial>
  </link>
  <!-- l_arm: frame on the left shoulder roll axis; arm hangs down along -z, 0.27 m long.
       Primitives (uniform density; centre in the link frame; I about the primitive centre):
       - front steel profile 15x3 mm: box 3 x 15 x 220 mm (x*y*z), steel 7850 kg/m^3, m 0.077715 kg, centre (0.012 0 -0.11),
         I = diag(0.000314908 0.000313509 1.51544e-06) kg m^2
       - rear steel profile 15x3 mm: box 3 x 15 x 220 mm (x*y*z), steel 7850 kg/m^3, m 0.077715 kg, centre (-0.012 0 -0.11),
         I = diag(0.000314908 0.000313509 1.51544e-06) kg m^2
       - hand block: box 30 x 30 x 50 mm (x*y*z), m 0.08 kg, centre (0 0 -0.245),
         I = diag(2.26667e-05 2.26667e-05 1.2e-05) kg m^2
       Sum: m 0.23543 kg, CoM (0 0 -0.155874) m; inertia about the CoM by the parallel-axis theorem:
       ixx 0.00161505 iyy 0.00163463 izz 3.74128e-05 ixy 0 ixz 0 iyz 0 kg m^2. -->
  <link name="l_arm">
    <inertial>
      <origin xyz="0 0 -0.155874" rpy="0 0 0"/>
      <mass value="0.23543"/>
      <inertia ixx="0.00161505" ixy="0" ixz="0" iyy="0.00163463" iyz="0" izz="3.74128e-05"/>
    </inertial>
  </link>
  <!-- shoulder pitch; positive swings the arm backward -->
  <joint name="l_shoulder_y" type="revolute">
    <parent link="torso"/>
    <child link="l_shoulder_link"/>
    <origin xyz="0 0.12 0.18" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="12" velocity="6.5"/>
  </joint>
  <!-- shoulder roll (collision of the arm with the torso is not modelled) -->
  <joint name="l_shoulder_x" type="revolute">
    <parent link="l_shoulder_link"/>
    <child link="l_arm"/>
    <origin xyz="0 0.03 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.2" upper="1.2" effort="12" velocity="6.5"/>
  </joint>
  <!-- r_shoulder_link: frame on the right shoulder pitch axis.
       Primitives (uniform density; centre in the link frame; I about the primitive centre):
       - shoulder_x motor-gear unit: cylinder r 15 mm, h 100 mm, axis x, m 0.35 kg, centre (0 -0.03 0),
         I = diag(3.9375e-05 0.000311354 0.000311354) kg m^2
       - shoulder bracket: box 40 x 30 x 40 mm (x*y*z), m 0.05 kg, centre (0 -0.015 0),
         I = diag(1.04167e-05 1.33333e-05 1.04167e-05) kg m^2
       Sum: m 0.4 kg, CoM (0 -0.028125 0) m; inertia about the CoM by the parallel-axis theorem:
       ixx 5.96354e-05 iyy 0.000324688 izz 0.000331615 ixy 0 ixz 0 iyz 0 kg m^2. -->
  <link name="r_shoulder_link">
    <inertial>
      <origin xyz="0 -0.028125 0" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="5.96354e-05" ixy="0" ixz="0" iyy="0.000324688" iyz="0" izz="0.000331615"/>
    </inertial>
  </link>
  <!-- r_arm: frame on the right shoulder roll axis; arm hangs down along -z, 0.27 m long.
       Primitives (uniform density; centre in the link frame; I about the primitive centre):
       - front steel profile 15x3 mm: box 3 x 15 x 220 mm (x*y*z), steel 7850 kg/m^3, m 0.077715 kg, centre (0.012 0 -0.11),
         I = diag(0.000314908 0.000313509 1.51544e-06) kg m^2
       - rear steel profile 15x3 mm: box 3 x 15 x 220 mm (x*y*z), steel 7850 kg/m^3, m 0.077715 kg, centre (-0.012 0 -0.11),
         I = diag(0.000314908 0.000313509 1.51544e-06) kg m^2
       - hand block: box 30 x 30 x 50 mm (x*y*z), m 0.08 kg, centre (0 0 -0.245),
         I = diag(2.26667e-05 2.26667e-05 1.2e-05) kg m^2
       Sum: m 0.23543 kg, CoM (0 0 -0.155874) m; inertia about the CoM by the parallel-axis theorem:
       ixx 0.00161505 iyy 0.00163463 izz 3.74128e-05 ixy 0 ixz 0 iyz 0 kg m^2. -->
  <link name="r_arm">
    <inertial>
      <origin xyz="0 0 -0.155874" rpy="0 0 0"/>
      <mass value="0.23543"/>
      <inertia ixx="0.00161505" ixy="0" ixz="0" iyy="0.00163463" iyz="0" izz="3.74128e-05"/>
    </inertial>
  </link>
  <!-- shoulder pitch; positive swings the arm backward -->
  <joint name="r_shoulder_y" type="revolute">
    <parent link="torso"/>
    <child link="r_shoulder_link"/>
    <origin xyz="0 -0.12 0.18" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="12" velocity="6.5"/>
  </joint>
  <!-- shoulder roll (collision of the arm with the torso is not modelled) -->
  <joint name="r_shoulder_x" type="revolute">
    <parent link="r_shoulder_link"/>
    <child link="r_arm"/>
    <origin xyz="0 -0.03 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.2" upper="1.2" effort="12" velocity="6.5"/>
  </joint>
</robot>

<?xml version="1.0"?>
<!-- stride: the biped of Kajita et al. 2002 (Table 1, Figure 8), 12 DOF, 56 kg.

     robotgen (firmware/robotgen) makes the robot table from this file and drives.txt beside it;
     what it needs of a URDF is in firmware/DESIGN.md section 2. Table 1 of the paper gives the
     lengths, the masses and the body inertia; everything else is chosen here, once, with the
     reason beside it.

     Frames. The root link "body" is the pelvis frame: x forward, y left, z up, origin midway
     between the hip joints. Each joint's origin is its offset from the previous joint, with no
     rotation: every link frame sits at the joint that moves it, aligned with the pelvis at the
     zero pose (legs straight down, feet flat). Positive angles follow the right-hand rule: positive
     knee bends the knee (shank back), positive hip pitch swings the thigh back, positive roll
     tilts left.

     Geometry. The hip yaw, roll and pitch axes meet at the hip point, +-0.06 m from the pelvis
     origin (half the 0.12 m pelvis width); the knee is 0.30 m (thigh) below it, the ankle 0.30 m
     (shank) below the knee, where the ankle pitch and roll axes meet; the sole centre is straight
     under the ankle (the foot box is centred on it).

     Links: each in the frame of the joint that moves it; COM offsets and the inertias of uniform
     boxes, I = m/12 (b^2 + c^2) about the axis normal to sides b and c, printed to full double
     precision. The body's inertia in Table 1 is exactly that of a uniform 20 kg box
     0.15 x 0.25 x 0.52 m (Ixx = m/12 (0.25^2 + 0.52^2) = 0.5548, Iyy = m/12 (0.15^2 + 0.52^2) =
     0.4882, Izz = m/12 (0.15^2 + 0.25^2) = 0.1417), so that is the body's box. Its COM sits
     0.2535 m above the pelvis origin: that puts the whole-body COM of the walking posture
     (drives.txt) at 0.5420 m above the floor, the paper's 0.542 m.

     Joint limits (rad): hip yaw +-0.8 (the circle walk turns pi/10 = 0.31 per step), hip roll
     +-0.5, hip pitch -1.6..0.6 (thigh forward is negative), knee 0..2.2 (no hyperextension),
     ankle pitch -1.2..0.9, ankle roll +-0.5; the same for both legs (the yaw and roll ranges are
     symmetric, so they are their own mirror). Speed 20 rad/s.

     Torque limits (effort). Standing on one bent leg the knee and hip pitch carry 56 kg x g =
     549 N at a lever of up to 0.3 sin(0.411) = 0.12 m, i.e. about 66 Nm static, several times that
     when the COM decelerates at a support exchange: 200 Nm knee and hip pitch (three times
     static). Hip roll carries the same load at the lateral COM offset (about 0.1 m in single
     support): 180 Nm. Ankle pitch / roll hold the ZMP inside the 0.21 x 0.10 m foot
     (549 N x 0.105 m = 58 Nm, 549 N x 0.05 m = 27 Nm): 150 / 120 Nm. Hip yaw: 150 Nm (see the
     gains in drives.txt). -->
<robot name="kajita2002">
  <!-- body: pelvis + torso + arms + head, one block; Table 1 mass and inertia -->
  <link name="body">
    <inertial>
      <origin xyz="0 0 0.2535" rpy="0 0 0"/>
      <mass value="20"/>
      <inertia ixx="0.5548333333333334" ixy="0" ixz="0" iyy="0.48816666666666675" iyz="0" izz="0.14166666666666666"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.2535" rpy="0 0 0"/>
      <geometry><box size="0.15 0.25 0.52"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.2535" rpy="0 0 0"/>
      <geometry><box size="0.15 0.25 0.52"/></geometry>
    </collision>
  </link>

  <!-- the left leg -->
  <joint name="l_hip_yaw" type="revolute">
    <parent link="body"/>
    <child link="l_crotch_yaw"/>
    <origin xyz="0 0.06 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8" upper="0.8" effort="150" velocity="20"/>
  </joint>
  <!-- the yaw stage above the hip point: COM 0.04 m above it, box 6 x 6 x 4 cm -->
  <link name="l_crotch_yaw">
    <inertial>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.0004333333333333333" ixy="0" ixz="0" iyy="0.0004333333333333333" iyz="0" izz="0.0006"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <geometry><box size="0.06 0.06 0.04"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <geometry><box size="0.06 0.06 0.04"/></geometry>
    </collision>
  </link>
  <joint name="l_hip_roll" type="revolute">
    <parent link="l_crotch_yaw"/>
    <child link="l_crotch_roll"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="180" velocity="20"/>
  </joint>
  <!-- the roll/pitch cross at the hip point: COM there, box 8 x 8 x 6 cm -->
  <link name="l_crotch_roll">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.0016666666666666666" ixy="0" ixz="0" iyy="0.0016666666666666666" iyz="0" izz="0.0021333333333333334"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.08 0.08 0.06"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.08 0.08 0.06"/></geometry>
    </collision>
  </link>
  <joint name="l_hip_pitch" type="revolute">
    <parent link="l_crotch_roll"/>
    <child link="l_thigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="0.6" effort="200" velocity="20"/>
  </joint>
  <!-- COM at mid-thigh (0.15 m below the hip), box 8 x 8 x 24 cm -->
  <link name="l_thigh">
    <inertial>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <mass value="5"/>
      <inertia ixx="0.02666666666666667" ixy="0" ixz="0" iyy="0.02666666666666667" iyz="0" izz="0.005333333333333334"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><box size="0.08 0.08 0.24"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><box size="0.08 0.08 0.24"/></geometry>
    </collision>
  </link>
  <joint name="l_knee" type="revolute">
    <parent link="l_thigh"/>
    <child link="l_shank"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.2" effort="200" velocity="20"/>
  </joint>
  <!-- COM at mid-shank (0.15 m below the knee), box 7 x 7 x 24 cm -->
  <link name="l_shank">
    <inertial>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <mass value="4"/>
      <inertia ixx="0.020833333333333332" ixy="0" ixz="0" iyy="0.020833333333333332" iyz="0" izz="0.003266666666666667"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><box size="0.07 0.07 0.24"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><box size="0.07 0.07 0.24"/></geometry>
    </collision>
  </link>
  <joint name="l_ankle_pitch" type="revolute">
    <parent link="l_shank"/>
    <child link="l_ankle_pitch"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.2" upper="0.9" effort="150" velocity="20"/>
  </joint>
  <!-- the ankle cross: COM at the ankle, box 8 x 8 x 5 cm -->
  <link name="l_ankle_pitch">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="3"/>
      <inertia ixx="0.0022250000000000004" ixy="0" ixz="0" iyy="0.0022250000000000004" iyz="0" izz="0.0032"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.08 0.08 0.05"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.08 0.08 0.05"/></geometry>
    </collision>
  </link>
  <joint name="l_ankle_roll" type="revolute">
    <parent link="l_ankle_pitch"/>
    <child link="l_foot"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="120" velocity="20"/>
  </joint>
  <!-- a sole plate 0.21 x 0.10 x 0.06 m whose bottom is the sole, 0.11 m under the
       ankle (ankle_to_sole, foot length and width come from this box), so its COM is 0.08 m
       under the ankle -->
  <link name="l_foot">
    <inertial>
      <origin xyz="0 0 -0.08" rpy="0 0 0"/>
      <mass value="3"/>
      <inertia ixx="0.0034000000000000002" ixy="0" ixz="0" iyy="0.011924999999999998" iyz="0" izz="0.013524999999999999"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.08" rpy="0 0 0"/>
      <geometry><box size="0.21 0.1 0.06"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.08" rpy="0 0 0"/>
      <geometry><box size="0.21 0.1 0.06"/></geometry>
    </collision>
  </link>

  <!-- the right leg -->
  <joint name="r_hip_yaw" type="revolute">
    <parent link="body"/>
    <child link="r_crotch_yaw"/>
    <origin xyz="0 -0.06 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8" upper="0.8" effort="150" velocity="20"/>
  </joint>
  <!-- the yaw stage above the hip point: COM 0.04 m above it, box 6 x 6 x 4 cm -->
  <link name="r_crotch_yaw">
    <inertial>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.0004333333333333333" ixy="0" ixz="0" iyy="0.0004333333333333333" iyz="0" izz="0.0006"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <geometry><box size="0.06 0.06 0.04"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <geometry><box size="0.06 0.06 0.04"/></geometry>
    </collision>
  </link>
  <joint name="r_hip_roll" type="revolute">
    <parent link="r_crotch_yaw"/>
    <child link="r_crotch_roll"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="180" velocity="20"/>
  </joint>
  <!-- the roll/pitch cross at the hip point: COM there, box 8 x 8 x 6 cm -->
  <link name="r_crotch_roll">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.0016666666666666666" ixy="0" ixz="0" iyy="0.0016666666666666666" iyz="0" izz="0.0021333333333333334"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.08 0.08 0.06"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.08 0.08 0.06"/></geometry>
    </collision>
  </link>
  <joint name="r_hip_pitch" type="revolute">
    <parent link="r_crotch_roll"/>
    <child link="r_thigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="0.6" effort="200" velocity="20"/>
  </joint>
  <!-- COM at mid-thigh (0.15 m below the hip), box 8 x 8 x 24 cm -->
  <link name="r_thigh">
    <inertial>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <mass value="5"/>
      <inertia ixx="0.02666666666666667" ixy="0" ixz="0" iyy="0.02666666666666667" iyz="0" izz="0.005333333333333334"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><box size="0.08 0.08 0.24"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><box size="0.08 0.08 0.24"/></geometry>
    </collision>
  </link>
  <joint name="r_knee" type="revolute">
    <parent link="r_thigh"/>
    <child link="r_shank"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.2" effort="200" velocity="20"/>
  </joint>
  <!-- COM at mid-shank (0.15 m below the knee), box 7 x 7 x 24 cm -->
  <link name="r_shank">
    <inertial>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <mass value="4"/>
      <inertia ixx="0.020833333333333332" ixy="0" ixz="0" iyy="0.020833333333333332" iyz="0" izz="0.003266666666666667"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><box size="0.07 0.07 0.24"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><box size="0.07 0.07 0.24"/></geometry>
    </collision>
  </link>
  <joint name="r_ankle_pitch" type="revolute">
    <parent link="r_shank"/>
    <child link="r_ankle_pitch"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.2" upper="0.9" effort="150" velocity="20"/>
  </joint>
  <!-- the ankle cross: COM at the ankle, box 8 x 8 x 5 cm -->
  <link name="r_ankle_pitch">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="3"/>
      <inertia ixx="0.0022250000000000004" ixy="0" ixz="0" iyy="0.0022250000000000004" iyz="0" izz="0.0032"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.08 0.08 0.05"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.08 0.08 0.05"/></geometry>
    </collision>
  </link>
  <joint name="r_ankle_roll" type="revolute">
    <parent link="r_ankle_pitch"/>
    <child link="r_foot"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="120" velocity="20"/>
  </joint>
  <!-- a sole plate 0.21 x 0.10 x 0.06 m whose bottom is the sole, 0.11 m under the
       ankle (ankle_to_sole, foot length and width come from this box), so its COM is 0.08 m
       under the ankle -->
  <link name="r_foot">
    <inertial>
      <origin xyz="0 0 -0.08" rpy="0 0 0"/>
      <mass value="3"/>
      <inertia ixx="0.0034000000000000002" ixy="0" ixz="0" iyy="0.011924999999999998" iyz="0" izz="0.013524999999999999"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.08" rpy="0 0 0"/>
      <geometry><box size="0.21 0.1 0.06"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.08" rpy="0 0 0"/>
      <geometry><box size="0.21 0.1 0.06"/></geometry>
    </collision>
  </link>
</robot>

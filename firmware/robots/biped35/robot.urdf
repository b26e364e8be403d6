<?xml version="1.0"?>
<!-- stride: a second biped, 12 DOF, 1.20 m tall, 35 kg: shorter and lighter than the paper's robot
     (firmware/robots/paper), with shanks longer than its thighs and a larger share of its mass in
     the torso (17 of 35 kg, 49%; the paper's 20 of 56 kg, 36%). robotgen (firmware/robotgen) makes
     its robot table from this file and drives.txt beside it: make ROBOT=firmware/robots/biped35/
     robot.urdf DRIVES=firmware/robots/biped35/drives.txt (tests/sil/test_robot2.sh).
     Frames as for the paper's robot (firmware/DESIGN.md section 2): the root link "body" is the
     pelvis frame, x forward, y left, z up, origin midway between the hip joints; each joint's
     origin is its offset from the previous joint, with no rotation; positive angles by the
     right-hand rule (positive knee bends it, positive hip pitch swings the thigh back).
     Geometry. Hip points +-0.07 m from the pelvis origin (pelvis 0.14 m wide); thigh 0.24 m, shank
     0.30 m (leg 0.54 m), ankle 0.08 m above the sole, sole centre straight under the ankle; foot
     0.18 x 0.09 m. Stretched legs put the pelvis 0.62 m above the floor and the top of the body box
     at 0.62 + 0.58 = 1.20 m.
     Masses: body 17 kg; per leg yaw stage 0.6, roll/pitch cross 1.2, thigh 2.6, shank 2.4, ankle
     cross 1.0, foot 1.2 = 9.0 kg; 17 + 2 x 9 = 35 kg. Inertias of uniform boxes,
     I = m/12 (b^2 + c^2), printed to full double precision.
     Walking posture (no posture record in drives.txt: robotgen computes it, firmware/core/
     posture.h): soles at y = +-(0.09 + 0.18 sin(pi/10) + 0.015) / 2 = +-0.0803, up to the
     millimetre +-0.081 m (1.1 cm outside the hips), pelvis 11/12 x 0.54 + 0.08 = 0.575 m, legs
     rolled atan(0.011 / 0.495) = 0.0222 rad, knee 0.8266 rad, hip pitch -0.4620, ankle pitch
     -0.3646 rad (the longer shank stands steeper), reach 0.5355 m, longest step 0.27 m
     (sqrt(0.495^2 + 0.135^2 + 0.011^2) = 0.5132 m inside the reach), whole-body COM 0.5913 m above
     the floor (above the pelvis: the heavy torso).
     Joint limits (rad): those of the paper's robot (hip yaw +-0.8, hip roll +-0.5, hip pitch
     -1.6..0.6, knee 0..2.2, ankle pitch -1.2..0.9, ankle roll +-0.5), speed 20 rad/s.
     Torque limits (effort), scaled from the paper's by the load: 35 kg x g = 343 N. Knee and hip
     pitch: 343 N at up to 0.24 sin(0.46) = 0.107 m is 37 Nm static, three times that at a support
     exchange: 120 Nm. Hip roll: 343 N at the lateral COM offset (about 0.1 m) x 3: 100 Nm. Ankle
     pitch / roll hold the ZMP in the 0.18 x 0.09 m foot (343 N x 0.09 m = 31 Nm, x 0.045 m =
     15 Nm) with the paper's margins (2.6 and 4.4 times): 85 / 70 Nm. Hip yaw 85 Nm. -->
<robot name="biped35">
  <!-- body: pelvis + torso + arms + head, one block: 17 kg, a box 0.14 x 0.24 x 0.56 m from 2 cm to 58 cm above the pelvis origin -->
  <link name="body">
    <inertial>
      <origin xyz="0 0 0.3" rpy="0 0 0"/>
      <mass value="17"/>
      <inertia ixx="0.5258666666666667" ixy="0" ixz="0" iyy="0.4720333333333334" iyz="0" izz="0.10936666666666668"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.3" rpy="0 0 0"/>
      <geometry><box size="0.14 0.24 0.56"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.3" rpy="0 0 0"/>
      <geometry><box size="0.14 0.24 0.56"/></geometry>
    </collision>
  </link>
  <!-- the left leg -->
  <joint name="l_hip_yaw" type="revolute">
    <parent link="body"/>
    <child link="l_crotch_yaw"/>
    <origin xyz="0 0.07 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8" upper="0.8" effort="85" velocity="20"/>
  </joint>
  <!-- the yaw stage above the hip point: COM 0.035 m above it, box 5 x 5 x 3.5 cm -->
  <link name="l_crotch_yaw">
    <inertial>
      <origin xyz="0 0 0.035" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.00018625000000000003" ixy="0" ixz="0" iyy="0.00018625000000000003" iyz="0" izz="0.00025"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.035" rpy="0 0 0"/>
      <geometry><box size="0.05 0.05 0.035"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.035" rpy="0 0 0"/>
      <geometry><box size="0.05 0.05 0.035"/></geometry>
    </collision>
  </link>
  <joint name="l_hip_roll" type="revolute">
    <parent link="l_crotch_yaw"/>
    <child link="l_crotch_roll"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="100" velocity="20"/>
  </joint>
  <!-- the roll/pitch cross at the hip point: COM there, box 7 x 7 x 5 cm -->
  <link name="l_crotch_roll">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.0007400000000000001" ixy="0" ixz="0" iyy="0.0007400000000000001" iyz="0" izz="0.00098"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.07 0.07 0.05"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.07 0.07 0.05"/></geometry>
    </collision>
  </link>
  <joint name="l_hip_pitch" type="revolute">
    <parent link="l_crotch_roll"/>
    <child link="l_thigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="0.6" effort="120" velocity="20"/>
  </joint>
  <!-- COM at mid-thigh (0.12 m below the hip), box 7 x 7 x 18 cm -->
  <link name="l_thigh">
    <inertial>
      <origin xyz="0 0 -0.12" rpy="0 0 0"/>
      <mass value="2.6"/>
      <inertia ixx="0.008081666666666668" ixy="0" ixz="0" iyy="0.008081666666666668" iyz="0" izz="0.002123333333333334"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.12" rpy="0 0 0"/>
      <geometry><box size="0.07 0.07 0.18"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.12" rpy="0 0 0"/>
      <geometry><box size="0.07 0.07 0.18"/></geometry>
    </collision>
  </link>
  <joint name="l_knee" type="revolute">
    <parent link="l_thigh"/>
    <child link="l_shank"/>
    <origin xyz="0 0 -0.24" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.2" effort="120" velocity="20"/>
  </joint>
  <!-- COM at mid-shank (0.15 m below the knee), box 6 x 6 x 24 cm: longer and lighter than the thigh -->
  <link name="l_shank">
    <inertial>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <mass value="2.4"/>
      <inertia ixx="0.01224" ixy="0" ixz="0" iyy="0.01224" iyz="0" izz="0.0014399999999999999"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><box size="0.06 0.06 0.24"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><box size="0.06 0.06 0.24"/></geometry>
    </collision>
  </link>
  <joint name="l_ankle_pitch" type="revolute">
    <parent link="l_shank"/>
    <child link="l_ankle_pitch"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.2" upper="0.9" effort="85" velocity="20"/>
  </joint>
  <!-- the ankle cross: COM at the ankle, box 7 x 7 x 4 cm -->
  <link name="l_ankle_pitch">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.0005416666666666666" ixy="0" ixz="0" iyy="0.0005416666666666666" iyz="0" izz="0.0008166666666666667"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.07 0.07 0.04"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.07 0.07 0.04"/></geometry>
    </collision>
  </link>
  <joint name="l_ankle_roll" type="revolute">
    <parent link="l_ankle_pitch"/>
    <child link="l_foot"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="70" velocity="20"/>
  </joint>
  <!-- a sole plate 0.18 x 0.09 x 0.05 m whose bottom is the sole (0.08 m under the ankle), so its COM is 0.055 m under the ankle -->
  <link name="l_foot">
    <inertial>
      <origin xyz="0 0 -0.055" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.00106" ixy="0" ixz="0" iyy="0.0034899999999999996" iyz="0" izz="0.004049999999999999"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.055" rpy="0 0 0"/>
      <geometry><box size="0.18 0.09 0.05"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.055" rpy="0 0 0"/>
      <geometry><box size="0.18 0.09 0.05"/></geometry>
    </collision>
  </link>
  <!-- the right leg -->
  <joint name="r_hip_yaw" type="revolute">
    <parent link="body"/>
    <child link="r_crotch_yaw"/>
    <origin xyz="0 -0.07 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8" upper="0.8" effort="85" velocity="20"/>
  </joint>
  <!-- mirror of l_crotch_yaw -->
  <link name="r_crotch_yaw">
    <inertial>
      <origin xyz="0 0 0.035" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.00018625000000000003" ixy="0" ixz="0" iyy="0.00018625000000000003" iyz="0" izz="0.00025"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.035" rpy="0 0 0"/>
      <geometry><box size="0.05 0.05 0.035"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.035" rpy="0 0 0"/>
      <geometry><box size="0.05 0.05 0.035"/></geometry>
    </collision>
  </link>
  <joint name="r_hip_roll" type="revolute">
    <parent link="r_crotch_yaw"/>
    <child link="r_crotch_roll"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="100" velocity="20"/>
  </joint>
  <!-- mirror of l_crotch_roll -->
  <link name="r_crotch_roll">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.0007400000000000001" ixy="0" ixz="0" iyy="0.0007400000000000001" iyz="0" izz="0.00098"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.07 0.07 0.05"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.07 0.07 0.05"/></geometry>
    </collision>
  </link>
  <joint name="r_hip_pitch" type="revolute">
    <parent link="r_crotch_roll"/>
    <child link="r_thigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="0.6" effort="120" velocity="20"/>
  </joint>
  <!-- mirror of l_thigh -->
  <link name="r_thigh">
    <inertial>
      <origin xyz="0 0 -0.12" rpy="0 0 0"/>
      <mass value="2.6"/>
      <inertia ixx="0.008081666666666668" ixy="0" ixz="0" iyy="0.008081666666666668" iyz="0" izz="0.002123333333333334"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.12" rpy="0 0 0"/>
      <geometry><box size="0.07 0.07 0.18"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.12" rpy="0 0 0"/>
      <geometry><box size="0.07 0.07 0.18"/></geometry>
    </collision>
  </link>
  <joint name="r_knee" type="revolute">
    <parent link="r_thigh"/>
    <child link="r_shank"/>
    <origin xyz="0 0 -0.24" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.2" effort="120" velocity="20"/>
  </joint>
  <!-- mirror of l_shank -->
  <link name="r_shank">
    <inertial>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <mass value="2.4"/>
      <inertia ixx="0.01224" ixy="0" ixz="0" iyy="0.01224" iyz="0" izz="0.0014399999999999999"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><box size="0.06 0.06 0.24"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><box size="0.06 0.06 0.24"/></geometry>
    </collision>
  </link>
  <joint name="r_ankle_pitch" type="revolute">
    <parent link="r_shank"/>
    <child link="r_ankle_pitch"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.2" upper="0.9" effort="85" velocity="20"/>
  </joint>
  <!-- mirror of l_ankle_pitch -->
  <link name="r_ankle_pitch">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.0005416666666666666" ixy="0" ixz="0" iyy="0.0005416666666666666" iyz="0" izz="0.0008166666666666667"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.07 0.07 0.04"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.07 0.07 0.04"/></geometry>
    </collision>
  </link>
  <joint name="r_ankle_roll" type="revolute">
    <parent link="r_ankle_pitch"/>
    <child link="r_foot"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="70" velocity="20"/>
  </joint>
  <!-- mirror of l_foot -->
  <link name="r_foot">
    <inertial>
      <origin xyz="0 0 -0.055" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.00106" ixy="0" ixz="0" iyy="0.0034899999999999996" iyz="0" izz="0.004049999999999999"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.055" rpy="0 0 0"/>
      <geometry><box size="0.18 0.09 0.05"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.055" rpy="0 0 0"/>
      <geometry><box size="0.18 0.09 0.05"/></geometry>
    </collision>
  </link>
</robot>

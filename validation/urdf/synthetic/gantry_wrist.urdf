<?xml version="1.0"?>
<!-- Written for dh-dynamics (issue 13): a vertical prismatic lift with its axis along the
     root's z but off its origin, a horizontal prismatic axis, then a spherical wrist whose
     three axes intersect in one point, written with pi/2 rounded as 1.5708 (not a quarter
     turn: kept as written), an axis given as -x, and a tool frame turned about the last
     axis (the tip). -->
<robot name="gantry_wrist">
  <link name="frame">
    <inertial>
      <origin xyz="0 0 0.5" rpy="0 0 0"/>
      <mass value="20"/>
      <inertia ixx="2" ixy="0" ixz="0" iyy="2" iyz="0" izz="1"/>
    </inertial>
  </link>
  <joint name="lift" type="prismatic">
    <parent link="frame"/>
    <child link="beam"/>
    <origin xyz="0.3 0.2 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="1" effort="1000" velocity="0.5"/>
  </joint>
  <link name="beam">
    <inertial>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <mass value="8"/>
      <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.7" iyz="0" izz="0.7"/>
    </inertial>
  </link>
  <joint name="traverse" type="prismatic">
    <parent link="beam"/>
    <child link="carriage"/>
    <origin xyz="0.2 0 -0.05" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.8" effort="500" velocity="0.5"/>
  </joint>
  <link name="carriage">
    <inertial>
      <origin xyz="0 0 -0.05" rpy="0 0 0"/>
      <mass value="3"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <joint name="wrist_1" type="revolute">
    <parent link="carriage"/>
    <child link="wrist_1_link"/>
    <origin xyz="0 0 -0.15" rpy="3.14159265359 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="50" velocity="3"/>
  </joint>
  <link name="wrist_1_link">
    <inertial>
      <origin xyz="0 0.01 0.05" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0.0001" izz="0.001"/>
    </inertial>
  </link>
  <joint name="wrist_2" type="revolute">
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <origin xyz="0 0 0.1" rpy="1.5708 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-2" upper="2" effort="30" velocity="3"/>
  </joint>
  <link name="wrist_2_link">
    <inertial>
      <origin xyz="0.02 0 0.03" rpy="0 0 0"/>
      <mass value="0.7"/>
      <inertia ixx="0.001" ixy="0" ixz="0.0001" iyy="0.0012" iyz="0" izz="0.0008"/>
    </inertial>
  </link>
  <joint name="wrist_3" type="revolute">
    <parent link="wrist_2_link"/>
    <child link="flange"/>
    <origin xyz="0 0 0" rpy="0 -1.5708 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="20" velocity="4"/>
  </joint>
  <link name="flange">
    <inertial>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.0003"/>
    </inertial>
  </link>
  <joint name="tool_joint" type="fixed">
    <parent link="flange"/>
    <child link="tool"/>
    <origin xyz="0 0 0.08" rpy="0 0 0.6"/>
  </joint>
  <link name="tool"/>
</robot>

<?xml version="1.0"?>
<!-- Written for dh-dynamics (issue 13) to exercise the D-H conversion where real arms do not:
     a turned and shifted first joint (the sensor pose), an axis along -z, skew, parallel and
     coincident joint lines, axes along no frame axis, a prismatic joint, a continuous joint,
     a fixed joint with a general rotation in the middle of the chain, full inertia tensors
     in turned <inertial> frames, and collision cylinders. -->
<robot name="skew_chain">
  <link name="foot">
    <inertial>
      <origin xyz="0.01 -0.02 0.03" rpy="0 0 0.4"/>
      <mass value="2.5"/>
      <inertia ixx="0.02" ixy="0.001" ixz="-0.002" iyy="0.03" iyz="0.0015" izz="0.025"/>
    </inertial>
  </link>
  <joint name="turn" type="revolute">
    <parent link="foot"/>
    <child link="column"/>
    <origin xyz="0.1 -0.05 0.2" rpy="0.3 -0.2 0.5"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/>
  </joint>
  <link name="column">
    <inertial>
      <origin xyz="0.02 0.01 0.1" rpy="0.1 0.2 0.3"/>
      <mass value="3.0"/>
      <inertia ixx="0.05" ixy="-0.002" ixz="0.003" iyy="0.06" iyz="0.001" izz="0.02"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.3"/></geometry>
    </collision>
  </link>
  <joint name="skew" type="revolute">
    <parent link="column"/>
    <child link="arm"/>
    <origin xyz="0.05 0.1 0.3" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0.6 0 0.8"/>
    <limit lower="-2" upper="2" effort="100" velocity="2"/>
  </joint>
  <link name="arm">
    <inertial>
      <origin xyz="0.2 0.01 -0.02" rpy="-0.3 0.1 0.2"/>
      <mass value="2.0"/>
      <inertia ixx="0.01" ixy="0.0005" ixz="0.0002" iyy="0.08" iyz="-0.0004" izz="0.085"/>
    </inertial>
  </link>
  <joint name="slide" type="prismatic">
    <parent link="arm"/>
    <child link="carriage"/>
    <origin xyz="0.4 0 0.02" rpy="0 0.7 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.2" upper="0.2" effort="200" velocity="0.5"/>
  </joint>
  <link name="carriage">
    <inertial>
      <origin xyz="0 0.03 0" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.004"/>
    </inertial>
  </link>
  <joint name="spin" type="continuous">
    <parent link="carriage"/>
    <child link="sleeve"/>
    <origin xyz="0 0.05 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>
  <link name="sleeve">
    <inertial>
      <origin xyz="0.01 0.04 0.02" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.002" ixy="0.0001" ixz="0" iyy="0.001" iyz="0.0002" izz="0.002"/>
    </inertial>
  </link>
  <joint name="sleeve_to_bracket" type="fixed">
    <parent link="sleeve"/>
    <child link="bracket"/>
    <origin xyz="0.03 0.12 -0.01" rpy="0.2 0.3 0.4"/>
  </joint>
  <link name="bracket">
    <inertial>
      <origin xyz="0.02 0 0.01" rpy="0.5 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0008" ixy="0" ixz="0.0001" iyy="0.0009" iyz="0" izz="0.0005"/>
    </inertial>
  </link>
  <joint name="tilt" type="revolute">
    <parent link="bracket"/>
    <child link="wrist"/>
    <origin xyz="0 0.1 0" rpy="0 0 0"/>
    <axis xyz="0.5773502691896258 0.5773502691896258 0.5773502691896258"/>
    <limit lower="-2" upper="2" effort="50" velocity="3"/>
  </joint>
  <link name="wrist">
    <inertial>
      <origin xyz="0.1 0 0" rpy="0 0.3 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.0003" ixy="0" ixz="0" iyy="0.0004" iyz="0" izz="0.0004"/>
    </inertial>
  </link>
  <joint name="roll" type="revolute">
    <parent link="wrist"/>
    <child link="hand"/>
    <origin xyz="0.2 0 0" rpy="0 0 0"/>
    <axis xyz="0.5773502691896258 0.5773502691896258 0.5773502691896258"/>
    <limit lower="-2" upper="2" effort="50" velocity="3"/>
  </joint>
  <link name="hand">
    <inertial>
      <origin xyz="0.01 0.02 0.05" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.0006" ixy="0" ixz="0" iyy="0.0006" iyz="0" izz="0.0003"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.1"/></geometry>
    </collision>
  </link>
</robot>

<?xml version="1.0"?>
<!-- ABB IRB 140 with an ATI Gamma F/T sensor, written from docs/irb140.md (shared spec).
     Joint origins/axes/limits/speeds: IRB 140 data sheet; masses: plausible split to 98 kg;
     inertias of the simple collision solids.  Frames: tool0 = flange rotated +90 deg about y
     (tool z along link_6 x); ft_sensor_joint is the measuring joint (sensor -> tool_adapter),
     tool_adapter is where a task tool (urdf/tool_*.urdf.xml) is attached. -->
<robot name="irb140">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.052" rpy="0 0 0"/>
      <mass value="22.5"/>
      <inertia ixx="0.12828" ixy="0" ixz="0" iyy="0.12828" iyz="0" izz="0.216"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.052" rpy="0 0 0"/>
      <geometry><box size="0.24 0.24 0.104"/></geometry>
      <material name="base_link_mat"><color rgba="0.6 0.6 0.6 1"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 0.052" rpy="0 0 0"/>
      <geometry><box size="0.24 0.24 0.104"/></geometry>
    </collision>
  </link>
  <link name="link_1">
    <inertial>
      <origin xyz="0.02 0 0.12" rpy="0 0 0"/>
      <mass value="35"/>
      <inertia ixx="0.266887" ixy="0" ixz="0" iyy="0.266887" iyz="0" izz="0.175"/>
    </inertial>
    <visual>
      <origin xyz="0.02 0 0.124" rpy="0 0 0"/>
      <geometry><cylinder radius="0.1" length="0.248"/></geometry>
      <material name="link_1_mat"><color rgba="0.9 0.45 0.1 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.02 0 0.124" rpy="0 0 0"/>
      <geometry><cylinder radius="0.1" length="0.248"/></geometry>
    </collision>
  </link>
  <link name="link_2">
    <inertial>
      <origin xyz="0 0 0.18" rpy="0 0 0"/>
      <mass value="16"/>
      <inertia ixx="0.2544" ixy="0" ixz="0" iyy="0.248533" iyz="0" izz="0.0325333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.18" rpy="0 0 0"/>
      <geometry><box size="0.1 0.12 0.42"/></geometry>
      <material name="link_2_mat"><color rgba="0.9 0.45 0.1 1"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 0.18" rpy="0 0 0"/>
      <geometry><box size="0.1 0.12 0.42"/></geometry>
    </collision>
  </link>
  <link name="link_3">
    <inertial>
      <origin xyz="0.14 0 0" rpy="0 0 0"/>
      <mass value="21"/>
      <inertia ixx="0.0504" ixy="0" ixz="0" iyy="0.252" iyz="0" izz="0.252"/>
    </inertial>
    <visual>
      <origin xyz="0.14 0 0" rpy="0 0 0"/>
      <geometry><box size="0.36 0.12 0.12"/></geometry>
      <material name="link_3_mat"><color rgba="0.9 0.45 0.1 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.14 0 0" rpy="0 0 0"/>
      <geometry><box size="0.36 0.12 0.12"/></geometry>
    </collision>
  </link>
  <link name="link_4">
    <inertial>
      <origin xyz="-0.04 0 0" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.00213333" ixy="0" ixz="0" iyy="0.00273333" iyz="0" izz="0.00273333"/>
    </inertial>
    <visual>
      <origin xyz="-0.04 0 0" rpy="0 0 0"/>
      <geometry><box size="0.1 0.08 0.08"/></geometry>
      <material name="link_4_mat"><color rgba="0.9 0.45 0.1 1"/></material>
    </visual>
    <collision>
      <origin xyz="-0.04 0 0" rpy="0 0 0"/>
      <geometry><box size="0.1 0.08 0.08"/></geometry>
    </collision>
  </link>
  <link name="link_5">
    <inertial>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.000816667" ixy="0" ixz="0" iyy="0.000708333" iyz="0" izz="0.000708333"/>
    </inertial>
    <visual>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <geometry><box size="0.06 0.07 0.07"/></geometry>
      <material name="link_5_mat"><color rgba="0.9 0.45 0.1 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <geometry><box size="0.06 0.07 0.07"/></geometry>
    </collision>
  </link>
  <link name="link_6">
    <inertial>
      <origin xyz="-0.0075 0 0" rpy="0 1.570796 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.000121875" ixy="0" ixz="0" iyy="0.000121875" iyz="0" izz="0.000225"/>
    </inertial>
    <visual>
      <origin xyz="-0.0075 0 0" rpy="0 1.570796 0"/>
      <geometry><cylinder radius="0.03" length="0.015"/></geometry>
      <material name="link_6_mat"><color rgba="0.6 0.6 0.6 1"/></material>
    </visual>
    <collision>
      <origin xyz="-0.0075 0 0" rpy="0 1.570796 0"/>
      <geometry><cylinder radius="0.03" length="0.015"/></geometry>
    </collision>
  </link>
  <link name="tool0">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.001"/>
      <inertia ixx="1e-8" ixy="0" ixz="0" iyy="1e-8" iyz="0" izz="1e-8"/>
    </inertial>
  </link>
  <link name="ft_sensor">
    <inertial>
      <origin xyz="0 0 0.0165" rpy="0 0 0"/>
      <mass value="0.26"/>
      <inertia ixx="0.000115001" ixy="0" ixz="0" iyy="0.000115001" iyz="0" izz="0.000182813"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.0165" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0375" length="0.033"/></geometry>
      <material name="ft_sensor_mat"><color rgba="0.2 0.2 0.2 1"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 0.0165" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0375" length="0.033"/></geometry>
    </collision>
  </link>
  <link name="tool_adapter">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.001"/>
      <inertia ixx="1e-8" ixy="0" ixz="0" iyy="1e-8" iyz="0" izz="1e-8"/>
    </inertial>
  </link>
  <joint name="joint_1" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0 0 0.104" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141593" upper="3.141593" velocity="3.490659" effort="300"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0.070 0 0.248" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.570796" upper="1.919862" velocity="3.490659" effort="300"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="joint_3" type="revolute">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="0 0 0.360" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-4.014257" upper="0.872665" velocity="4.537856" effort="150"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="joint_4" type="revolute">
    <parent link="link_3"/>
    <child link="link_4"/>
    <origin xyz="0.380 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.490659" upper="3.490659" velocity="6.283185" effort="30"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="joint_5" type="revolute">
    <parent link="link_4"/>
    <child link="link_5"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.007129" upper="2.007129" velocity="6.283185" effort="30"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="joint_6" type="revolute">
    <parent link="link_5"/>
    <child link="link_6"/>
    <origin xyz="0.065 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-6.981317" upper="6.981317" velocity="7.853982" effort="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="joint_6-tool0" type="fixed">
    <parent link="link_6"/>
    <child link="tool0"/>
    <origin xyz="0 0 0" rpy="0 1.570796327 0"/>
  </joint>
  <joint name="tool0-ft_sensor" type="fixed">
    <parent link="tool0"/>
    <child link="ft_sensor"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="ft_sensor_joint" type="fixed">
    <parent link="ft_sensor"/>
    <child link="tool_adapter"/>
    <origin xyz="0 0 0.033" rpy="0 0 0"/>
  </joint>
</robot>

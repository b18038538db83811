<?xml version="1.0"?>
<!-- Tool for the transmission valve body: an adapter plate on the ATI Gamma and the valve plug
     held in it.  A fragment: its root joint hangs on irb140.urdf's tool_adapter link; the
     cell merges it into the robot before loading.  tcp is the plug tip, z along the plug axis.
     The plug is a cylinder (loaded as an implicit cylinder); radius and length are rewritten
     by the task (placeholders PLUG_RADIUS, PLUG_LENGTH, PLUG_CENTRE). -->
<robot name="tool_valve_plug">
  <link name="plug_adapter">
    <inertial>
      <origin xyz="0 0 0.005" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="2.33e-05" ixy="0" ixz="0" iyy="2.33e-05" iyz="0" izz="4.5e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.005" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.01"/></geometry>
      <material name="adapter_mat"><color rgba="0.75 0.75 0.8 1"/></material>
    </visual>
  </link>
  <joint name="tool_adapter-plug_adapter" type="fixed">
    <parent link="tool_adapter"/>
    <child link="plug_adapter"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="plug">
    <inertial>
      <origin xyz="0 0 PLUG_CENTRE" rpy="0 0 0"/>
      <mass value="0.035"/>
      <inertia ixx="5e-06" ixy="0" ixz="0" iyy="5e-06" iyz="0" izz="6.3e-07"/>
    </inertial>
    <visual>
      <origin xyz="0 0 PLUG_CENTRE" rpy="0 0 0"/>
      <geometry><cylinder radius="PLUG_RADIUS" length="PLUG_LENGTH"/></geometry>
      <material name="plug_mat"><color rgba="0.85 0.7 0.2 1"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 PLUG_CENTRE" rpy="0 0 0"/>
      <geometry><cylinder radius="PLUG_RADIUS" length="PLUG_LENGTH"/></geometry>
    </collision>
  </link>
  <joint name="plug_adapter-plug" type="fixed">
    <parent link="plug_adapter"/>
    <child link="plug"/>
    <origin xyz="0 0 0.01" rpy="0 0 0"/>
  </joint>
  <link name="tcp">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.001"/>
      <inertia ixx="1e-8" ixy="0" ixz="0" iyy="1e-8" iyz="0" izz="1e-8"/>
    </inertial>
  </link>
  <joint name="plug-tcp" type="fixed">
    <parent link="plug"/>
    <child link="tcp"/>
    <origin xyz="0 0 PLUG_LENGTH" rpy="0 0 0"/>
  </joint>
</robot>

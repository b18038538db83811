<?xml version="1.0"?>
<!-- Tool for the sun-gear assembly: an adapter plate on the ATI Gamma and the 31-tooth sun
     gear held in it.  A fragment: its root joint hangs on irb140.urdf's tool_adapter link;
     the cell merges it into the robot before loading.  tcp is the centre of the gear's
     bottom face, z along the gear axis; tooth 0 lies on tool +x, tooth k at k 360/31 deg.
     The gear is a hub cylinder at the root radius plus one box per tooth (straight-sided
     teeth, no chamfer), all convex pieces.  Sizes are rewritten by the task (placeholders
     SUN_ROOT_RADIUS, SUN_LENGTH, SUN_MID, SUN_TOOTH_RADIAL, SUN_TOOTH_WIDTH,
     SUN_TOOTH_<k>_X/Y); this file was written by a loop over k (31 teeth), which is why
     the tooth blocks differ only in k and their angle. -->
<robot name="tool_sun_gear">
  <link name="sun_adapter">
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
  <joint name="tool_adapter-sun_adapter" type="fixed">
    <parent link="tool_adapter"/>
    <child link="sun_adapter"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="sun">
    <inertial>
      <origin xyz="0 0 SUN_MID" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="3.0e-06" ixy="0" ixz="0" iyy="3.0e-06" iyz="0" izz="5.5e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 SUN_MID" rpy="0 0 0"/>
      <geometry><cylinder radius="SUN_ROOT_RADIUS" length="SUN_LENGTH"/></geometry>
      <material name="sun_mat"><color rgba="0.85 0.7 0.3 1"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 SUN_MID" rpy="0 0 0"/>
      <geometry><cylinder radius="SUN_ROOT_RADIUS" length="SUN_LENGTH"/></geometry>
    </collision>
    <visual>
      <origin xyz="SUN_TOOTH_0_X SUN_TOOTH_0_Y SUN_MID" rpy="0 0 0.000000"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
      <material name="sun_mat"><color rgba="0.85 0.7 0.3 1"/></material>
    </visual>
    <collision>
      <origin xyz="SUN_TOOTH_0_X SUN_TOOTH_0_Y SUN_MID" rpy="0 0 0.000000"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
    </collision>
    <visual>
      <origin xyz="SUN_TOOTH_1_X SUN_TOOTH_1_Y SUN_MID" rpy="0 0 0.202683"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
      <material name="sun_mat"><color rgba="0.85 0.7 0.3 1"/></material>
    </visual>
    <collision>
      <origin xyz="SUN_TOOTH_1_X SUN_TOOTH_1_Y SUN_MID" rpy="0 0 0.202683"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
    </collision>
    <visual>
      <origin xyz="SUN_TOOTH_2_X SUN_TOOTH_2_Y SUN_MID" rpy="0 0 0.405367"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
      <material name="sun_mat"><color rgba="0.85 0.7 0.3 1"/></material>
    </visual>
    <collision>
      <origin xyz="SUN_TOOTH_2_X SUN_TOOTH_2_Y SUN_MID" rpy="0 0 0.405367"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
    </collision>
    <visual>
      <origin xyz="SUN_TOOTH_3_X SUN_TOOTH_3_Y SUN_MID" rpy="0 0 0.608050"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
      <material name="sun_mat"><color rgba="0.85 0.7 0.3 1"/></material>
    </visual>
    <collision>
      <origin xyz="SUN_TOOTH_3_X SUN_TOOTH_3_Y SUN_MID" rpy="0 0 0.608050"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
    </collision>
    <visual>
      <origin xyz="SUN_TOOTH_4_X SUN_TOOTH_4_Y SUN_MID" rpy="0 0 0.810734"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
      <material name="sun_mat"><color rgba="0.85 0.7 0.3 1"/></material>
    </visual>
    <collision>
      <origin xyz="SUN_TOOTH_4_X SUN_TOOTH_4_Y SUN_MID" rpy="0 0 0.810734"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
    </collision>
    <visual>
      <origin xyz="SUN_TOOTH_5_X SUN_TOOTH_5_Y SUN_MID" rpy="0 0 1.013417"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
      <material name="sun_mat"><color rgba="0.85 0.7 0.3 1"/></material>
    </visual>
    <collision>
      <origin xyz="SUN_TOOTH_5_X SUN_TOOTH_5_Y SUN_MID" rpy="0 0 1.013417"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
    </collision>
    <visual>
      <origin xyz="SUN_TOOTH_6_X SUN_TOOTH_6_Y SUN_MID" rpy="0 0 1.216100"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
      <material name="sun_mat"><color rgba="0.85 0.7 0.3 1"/></material>
    </visual>
    <collision>
      <origin xyz="SUN_TOOTH_6_X SUN_TOOTH_6_Y SUN_MID" rpy="0 0 1.216100"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
    </collision>
    <visual>
      <origin xyz="SUN_TOOTH_7_X SUN_TOOTH_7_Y SUN_MID" rpy="0 0 1.418784"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
      <material name="sun_mat"><color rgba="0.85 0.7 0.3 1"/></material>
    </visual>
    <collision>
      <origin xyz="SUN_TOOTH_7_X SUN_TOOTH_7_Y SUN_MID" rpy="0 0 1.418784"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
    </collision>
    <visual>
      <origin xyz="SUN_TOOTH_8_X SUN_TOOTH_8_Y SUN_MID" rpy="0 0 1.621467"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
      <material name="sun_mat"><color rgba="0.85 0.7 0.3 1"/></material>
    </visual>
    <collision>
      <origin xyz="SUN_TOOTH_8_X SUN_TOOTH_8_Y SUN_MID" rpy="0 0 1.621467"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
    </collision>
    <visual>
      <origin xyz="SUN_TOOTH_9_X SUN_TOOTH_9_Y SUN_MID" rpy="0 0 1.824151"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
      <material name="sun_mat"><color rgba="0.85 0.7 0.3 1"/></material>
    </visual>
    <collision>
      <origin xyz="SUN_TOOTH_9_X SUN_TOOTH_9_Y SUN_MID" rpy="0 0 1.824151"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
    </collision>
    <visual>
      <origin xyz="SUN_TOOTH_10_X SUN_TOOTH_10_Y SUN_MID" rpy="0 0 2.026834"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
      <material name="sun_mat"><color rgba="0.85 0.7 0.3 1"/></material>
    </visual>
    <collision>
      <origin xyz="SUN_TOOTH_10_X SUN_TOOTH_10_Y SUN_MID" rpy="0 0 2.026834"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
    </collision>
    <visual>
      <origin xyz="SUN_TOOTH_11_X SUN_TOOTH_11_Y SUN_MID" rpy="0 0 2.229517"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
      <material name="sun_mat"><color rgba="0.85 0.7 0.3 1"/></material>
    </visual>
    <collision>
      <origin xyz="SUN_TOOTH_11_X SUN_TOOTH_11_Y SUN_MID" rpy="0 0 2.229517"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
    </collision>
    <visual>
      <origin xyz="SUN_TOOTH_12_X SUN_TOOTH_12_Y SUN_MID" rpy="0 0 2.432201"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
      <material name="sun_mat"><color rgba="0.85 0.7 0.3 1"/></material>
    </visual>
    <collision>
      <origin xyz="SUN_TOOTH_12_X SUN_TOOTH_12_Y SUN_MID" rpy="0 0 2.432201"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
    </collision>
    <visual>
      <origin xyz="SUN_TOOTH_13_X SUN_TOOTH_13_Y SUN_MID" rpy="0 0 2.634884"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
      <material name="sun_mat"><color rgba="0.85 0.7 0.3 1"/></material>
    </visual>
    <collision>
      <origin xyz="SUN_TOOTH_13_X SUN_TOOTH_13_Y SUN_MID" rpy="0 0 2.634884"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
    </collision>
    <visual>
      <origin xyz="SUN_TOOTH_14_X SUN_TOOTH_14_Y SUN_MID" rpy="0 0 2.837568"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
      <material name="sun_mat"><color rgba="0.85 0.7 0.3 1"/></material>
    </visual>
    <collision>
      <origin xyz="SUN_TOOTH_14_X SUN_TOOTH_14_Y SUN_MID" rpy="0 0 2.837568"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
    </collision>
    <visual>
      <origin xyz="SUN_TOOTH_15_X SUN_TOOTH_15_Y SUN_MID" rpy="0 0 3.040251"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
      <material name="sun_mat"><color rgba="0.85 0.7 0.3 1"/></material>
    </visual>
    <collision>
      <origin xyz="SUN_TOOTH_15_X SUN_TOOTH_15_Y SUN_MID" rpy="0 0 3.040251"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
    </collision>
    <visual>
      <origin xyz="SUN_TOOTH_16_X SUN_TOOTH_16_Y SUN_MID" rpy="0 0 3.242934"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
      <material name="sun_mat"><color rgba="0.85 0.7 0.3 1"/></material>
    </visual>
    <collision>
      <origin xyz="SUN_TOOTH_16_X SUN_TOOTH_16_Y SUN_MID" rpy="0 0 3.242934"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
    </collision>
    <visual>
      <origin xyz="SUN_TOOTH_17_X SUN_TOOTH_17_Y SUN_MID" rpy="0 0 3.445618"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
      <material name="sun_mat"><color rgba="0.85 0.7 0.3 1"/></material>
    </visual>
    <collision>
      <origin xyz="SUN_TOOTH_17_X SUN_TOOTH_17_Y SUN_MID" rpy="0 0 3.445618"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
    </collision>
    <visual>
      <origin xyz="SUN_TOOTH_18_X SUN_TOOTH_18_Y SUN_MID" rpy="0 0 3.648301"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
      <material name="sun_mat"><color rgba="0.85 0.7 0.3 1"/></material>
    </visual>
    <collision>
      <origin xyz="SUN_TOOTH_18_X SUN_TOOTH_18_Y SUN_MID" rpy="0 0 3.648301"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
    </collision>
    <visual>
      <origin xyz="SUN_TOOTH_19_X SUN_TOOTH_19_Y SUN_MID" rpy="0 0 3.850985"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
      <material name="sun_mat"><color rgba="0.85 0.7 0.3 1"/></material>
    </visual>
    <collision>
      <origin xyz="SUN_TOOTH_19_X SUN_TOOTH_19_Y SUN_MID" rpy="0 0 3.850985"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
    </collision>
    <visual>
      <origin xyz="SUN_TOOTH_20_X SUN_TOOTH_20_Y SUN_MID" rpy="0 0 4.053668"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
      <material name="sun_mat"><color rgba="0.85 0.7 0.3 1"/></material>
    </visual>
    <collision>
      <origin xyz="SUN_TOOTH_20_X SUN_TOOTH_20_Y SUN_MID" rpy="0 0 4.053668"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
    </collision>
    <visual>
      <origin xyz="SUN_TOOTH_21_X SUN_TOOTH_21_Y SUN_MID" rpy="0 0 4.256351"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
      <material name="sun_mat"><color rgba="0.85 0.7 0.3 1"/></material>
    </visual>
    <collision>
      <origin xyz="SUN_TOOTH_21_X SUN_TOOTH_21_Y SUN_MID" rpy="0 0 4.256351"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
    </collision>
    <visual>
      <origin xyz="SUN_TOOTH_22_X SUN_TOOTH_22_Y SUN_MID" rpy="0 0 4.459035"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
      <material name="sun_mat"><color rgba="0.85 0.7 0.3 1"/></material>
    </visual>
    <collision>
      <origin xyz="SUN_TOOTH_22_X SUN_TOOTH_22_Y SUN_MID" rpy="0 0 4.459035"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
    </collision>
    <visual>
      <origin xyz="SUN_TOOTH_23_X SUN_TOOTH_23_Y SUN_MID" rpy="0 0 4.661718"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
      <material name="sun_mat"><color rgba="0.85 0.7 0.3 1"/></material>
    </visual>
    <collision>
      <origin xyz="SUN_TOOTH_23_X SUN_TOOTH_23_Y SUN_MID" rpy="0 0 4.661718"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
    </collision>
    <visual>
      <origin xyz="SUN_TOOTH_24_X SUN_TOOTH_24_Y SUN_MID" rpy="0 0 4.864402"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
      <material name="sun_mat"><color rgba="0.85 0.7 0.3 1"/></material>
    </visual>
    <collision>
      <origin xyz="SUN_TOOTH_24_X SUN_TOOTH_24_Y SUN_MID" rpy="0 0 4.864402"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
    </collision>
    <visual>
      <origin xyz="SUN_TOOTH_25_X SUN_TOOTH_25_Y SUN_MID" rpy="0 0 5.067085"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
      <material name="sun_mat"><color rgba="0.85 0.7 0.3 1"/></material>
    </visual>
    <collision>
      <origin xyz="SUN_TOOTH_25_X SUN_TOOTH_25_Y SUN_MID" rpy="0 0 5.067085"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
    </collision>
    <visual>
      <origin xyz="SUN_TOOTH_26_X SUN_TOOTH_26_Y SUN_MID" rpy="0 0 5.269768"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
      <material name="sun_mat"><color rgba="0.85 0.7 0.3 1"/></material>
    </visual>
    <collision>
      <origin xyz="SUN_TOOTH_26_X SUN_TOOTH_26_Y SUN_MID" rpy="0 0 5.269768"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
    </collision>
    <visual>
      <origin xyz="SUN_TOOTH_27_X SUN_TOOTH_27_Y SUN_MID" rpy="0 0 5.472452"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
      <material name="sun_mat"><color rgba="0.85 0.7 0.3 1"/></material>
    </visual>
    <collision>
      <origin xyz="SUN_TOOTH_27_X SUN_TOOTH_27_Y SUN_MID" rpy="0 0 5.472452"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
    </collision>
    <visual>
      <origin xyz="SUN_TOOTH_28_X SUN_TOOTH_28_Y SUN_MID" rpy="0 0 5.675135"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
      <material name="sun_mat"><color rgba="0.85 0.7 0.3 1"/></material>
    </visual>
    <collision>
      <origin xyz="SUN_TOOTH_28_X SUN_TOOTH_28_Y SUN_MID" rpy="0 0 5.675135"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
    </collision>
    <visual>
      <origin xyz="SUN_TOOTH_29_X SUN_TOOTH_29_Y SUN_MID" rpy="0 0 5.877819"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
      <material name="sun_mat"><color rgba="0.85 0.7 0.3 1"/></material>
    </visual>
    <collision>
      <origin xyz="SUN_TOOTH_29_X SUN_TOOTH_29_Y SUN_MID" rpy="0 0 5.877819"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
    </collision>
    <visual>
      <origin xyz="SUN_TOOTH_30_X SUN_TOOTH_30_Y SUN_MID" rpy="0 0 6.080502"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
      <material name="sun_mat"><color rgba="0.85 0.7 0.3 1"/></material>
    </visual>
    <collision>
      <origin xyz="SUN_TOOTH_30_X SUN_TOOTH_30_Y SUN_MID" rpy="0 0 6.080502"/>
      <geometry><box size="SUN_TOOTH_RADIAL SUN_TOOTH_WIDTH SUN_LENGTH"/></geometry>
    </collision>
  </link>
  <joint name="sun_adapter-sun" type="fixed">
    <parent link="sun_adapter"/>
    <child link="sun"/>
    <origin xyz="0 0 0.01" rpy="0 0 0"/>
  </joint>
  <link name="tcp">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.001"/>
      <inertia ixx="1e-8" ixy="0" ixz="0" iyy="1e-8" iyz="0" izz="1e-8"/>
    </inertial>
  </link>
  <joint name="sun-tcp" type="fixed">
    <parent link="sun"/>
    <child link="tcp"/>
    <origin xyz="0 0 SUN_LENGTH" rpy="0 0 0"/>
  </joint>
</robot>

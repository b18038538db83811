<?xml version="1.0"?>
<!-- Tool for the pentagonal puzzle: an adapter plate on the ATI Gamma and the pentagonal
     prism piece held in it.  A fragment: its root joint hangs on irb140.urdf's tool_adapter
     link; the cell merges it into the robot before loading.  tcp is the centre of the piece's
     bottom face, z along the piece axis; vertex 0 of the pentagon lies on tool +x.
     The piece is the union of five boxes, one per edge: box k spans from the axis to edge k
     (normal at 36 + 72 k degrees), as wide as the edge.  The union is exactly the pentagonal
     prism (each box covers its edge's sector triangle and stays inside the pentagon), and
     boxes give exact, steady contacts.  Sizes are rewritten by the task (placeholders
     PIECE_INRADIUS, PIECE_EDGE, PIECE_LENGTH, PIECE_MID, PIECE_SECTOR_<k>_X/Y). -->
<robot name="tool_pentagon">
  <link name="piece_adapter">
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
  <joint name="tool_adapter-piece_adapter" type="fixed">
    <parent link="tool_adapter"/>
    <child link="piece_adapter"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="piece">
    <inertial>
      <origin xyz="0 0 PIECE_MID" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="2.7e-06" ixy="0" ixz="0" iyy="2.7e-06" iyz="0" izz="2.0e-06"/>
    </inertial>
    <visual>
      <origin xyz="PIECE_SECTOR_0_X PIECE_SECTOR_0_Y PIECE_MID" rpy="0 0 0.628319"/>
      <geometry><box size="PIECE_INRADIUS PIECE_EDGE PIECE_LENGTH"/></geometry>
      <material name="piece_mat"><color rgba="0.8 0.8 0.85 1"/></material>
    </visual>
    <visual>
      <origin xyz="PIECE_SECTOR_1_X PIECE_SECTOR_1_Y PIECE_MID" rpy="0 0 1.884956"/>
      <geometry><box size="PIECE_INRADIUS PIECE_EDGE PIECE_LENGTH"/></geometry>
      <material name="piece_mat"><color rgba="0.8 0.8 0.85 1"/></material>
    </visual>
    <visual>
      <origin xyz="PIECE_SECTOR_2_X PIECE_SECTOR_2_Y PIECE_MID" rpy="0 0 3.141593"/>
      <geometry><box size="PIECE_INRADIUS PIECE_EDGE PIECE_LENGTH"/></geometry>
      <material name="piece_mat"><color rgba="0.8 0.8 0.85 1"/></material>
    </visual>
    <visual>
      <origin xyz="PIECE_SECTOR_3_X PIECE_SECTOR_3_Y PIECE_MID" rpy="0 0 4.398230"/>
      <geometry><box size="PIECE_INRADIUS PIECE_EDGE PIECE_LENGTH"/></geometry>
      <material name="piece_mat"><color rgba="0.8 0.8 0.85 1"/></material>
    </visual>
    <visual>
      <origin xyz="PIECE_SECTOR_4_X PIECE_SECTOR_4_Y PIECE_MID" rpy="0 0 5.654867"/>
      <geometry><box size="PIECE_INRADIUS PIECE_EDGE PIECE_LENGTH"/></geometry>
      <material name="piece_mat"><color rgba="0.8 0.8 0.85 1"/></material>
    </visual>
    <collision>
      <origin xyz="PIECE_SECTOR_0_X PIECE_SECTOR_0_Y PIECE_MID" rpy="0 0 0.628319"/>
      <geometry><box size="PIECE_INRADIUS PIECE_EDGE PIECE_LENGTH"/></geometry>
    </collision>
    <collision>
      <origin xyz="PIECE_SECTOR_1_X PIECE_SECTOR_1_Y PIECE_MID" rpy="0 0 1.884956"/>
      <geometry><box size="PIECE_INRADIUS PIECE_EDGE PIECE_LENGTH"/></geometry>
    </collision>
    <collision>
      <origin xyz="PIECE_SECTOR_2_X PIECE_SECTOR_2_Y PIECE_MID" rpy="0 0 3.141593"/>
      <geometry><box size="PIECE_INRADIUS PIECE_EDGE PIECE_LENGTH"/></geometry>
    </collision>
    <collision>
      <origin xyz="PIECE_SECTOR_3_X PIECE_SECTOR_3_Y PIECE_MID" rpy="0 0 4.398230"/>
      <geometry><box size="PIECE_INRADIUS PIECE_EDGE PIECE_LENGTH"/></geometry>
    </collision>
    <collision>
      <origin xyz="PIECE_SECTOR_4_X PIECE_SECTOR_4_Y PIECE_MID" rpy="0 0 5.654867"/>
      <geometry><box size="PIECE_INRADIUS PIECE_EDGE PIECE_LENGTH"/></geometry>
    </collision>
  </link>
  <joint name="piece_adapter-piece" type="fixed">
    <parent link="piece_adapter"/>
    <child link="piece"/>
    <origin xyz="0 0 0.01" rpy="0 0 0"/>
  </joint>
  <link name="tcp">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.001"/>
      <inertia ixx="1e-8" ixy="0" ixz="0" iyy="1e-8" iyz="0" izz="1e-8"/>
    </inertial>
  </link>
  <joint name="piece-tcp" type="fixed">
    <parent link="piece"/>
    <child link="tcp"/>
    <origin xyz="0 0 PIECE_LENGTH" rpy="0 0 0"/>
  </joint>
</robot>

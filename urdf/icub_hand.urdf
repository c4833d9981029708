<?xml version="1.0"?>
<!-- Written by urdf/generate.py: edit the numbers there. -->
<robot name="icub_hand">
  <link name="palm">
    <inertial><mass value="0.1"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial>
    <visual><geometry><box size="0.047 0.05 0.025"/></geometry></visual>
    <collision><geometry><box size="0.047 0.05 0.025"/></geometry></collision>
  </link>
  <joint name="index_aa" type="revolute"><parent link="palm"/><child link="index_knuckle"/><origin xyz="-0.008 0.025 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-0.261799" upper="0.261799" effort="10.0" velocity="100"/></joint>
  <link name="index_knuckle">
    <inertial><origin xyz="0 0 0"/><mass value="0.0001"/><inertia ixx="1e-09" ixy="0" ixz="0" iyy="1e-09" iyz="0" izz="1e-09"/></inertial>
  </link>
  <joint name="index_mcp" type="revolute"><parent link="index_knuckle"/><child link="index_proximal"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="0" upper="1.5708" effort="10.0" velocity="100"/></joint>
  <link name="index_proximal">
    <inertial><origin xyz="0 0.01295 0"/><mass value="0.012"/><inertia ixx="4.68e-07" ixy="0" ixz="0" iyy="9.6e-08" iyz="0" izz="4.68e-07"/></inertial>
    <visual><origin xyz="0 0.01295 0" rpy="1.5708 0 0"/><geometry><cylinder radius="0.006" length="0.0259"/></geometry></visual>
    <visual><origin xyz="0 0.0259 0"/><geometry><sphere radius="0.006"/></geometry></visual>
    <collision><origin xyz="0 0.01295 0" rpy="1.5708 0 0"/><geometry><cylinder radius="0.006" length="0.0259"/></geometry></collision>
    <collision><origin xyz="0 0.0259 0"/><geometry><sphere radius="0.006"/></geometry></collision>
  </link>
  <joint name="index_pip" type="revolute"><parent link="index_proximal"/><child link="index_medial"/><origin xyz="0 0.0259 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="0" upper="1.5708" effort="10.0" velocity="100"/></joint>
  <link name="index_medial">
    <inertial><origin xyz="0 0.011 0"/><mass value="0.011"/><inertia ixx="3.09e-07" ixy="0" ixz="0" iyy="8.8e-08" iyz="0" izz="3.09e-07"/></inertial>
    <visual><origin xyz="0 0.011 0" rpy="1.5708 0 0"/><geometry><cylinder radius="0.006" length="0.022"/></geometry></visual>
    <visual><origin xyz="0 0.022 0"/><geometry><sphere radius="0.006"/></geometry></visual>
    <collision><origin xyz="0 0.011 0" rpy="1.5708 0 0"/><geometry><cylinder radius="0.006" length="0.022"/></geometry></collision>
    <collision><origin xyz="0 0.022 0"/><geometry><sphere radius="0.006"/></geometry></collision>
  </link>
  <joint name="index_dip" type="revolute"><parent link="index_medial"/><child link="index_distal"/><origin xyz="0 0.022 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="0" upper="1.5708" effort="10.0" velocity="100"/></joint>
  <link name="index_distal">
    <inertial><origin xyz="0 0.0084 0"/><mass value="0.011"/><inertia ixx="2.24e-07" ixy="0" ixz="0" iyy="8.8e-08" iyz="0" izz="2.24e-07"/></inertial>
    <visual><origin xyz="0 0.0084 0" rpy="1.5708 0 0"/><geometry><cylinder radius="0.006" length="0.0168"/></geometry></visual>
    <visual><origin xyz="0 0.0168 0"/><geometry><sphere radius="0.006"/></geometry></visual>
    <collision><origin xyz="0 0.0084 0" rpy="1.5708 0 0"/><geometry><cylinder radius="0.006" length="0.0168"/></geometry></collision>
    <collision><origin xyz="0 0.0168 0"/><geometry><sphere radius="0.006"/></geometry></collision>
  </link>
  <joint name="index_tip" type="fixed"><parent link="index_distal"/><child link="index_tip"/><origin xyz="0 0.0168 0" rpy="0 0 0"/></joint>
  <link name="index_tip">
    <inertial><origin xyz="0 0 0"/><mass value="0.0001"/><inertia ixx="1e-09" ixy="0" ixz="0" iyy="1e-09" iyz="0" izz="1e-09"/></inertial>
  </link>
  <joint name="middle_mcp" type="fixed"><parent link="palm"/><child link="middle_proximal"/><origin xyz="0.006 0.025 0" rpy="0 0 0"/></joint>
  <link name="middle_proximal">
    <inertial><origin xyz="0 0.01295 0"/><mass value="0.012"/><inertia ixx="4.68e-07" ixy="0" ixz="0" iyy="9.6e-08" iyz="0" izz="4.68e-07"/></inertial>
    <visual><origin xyz="0 0.01295 0" rpy="1.5708 0 0"/><geometry><cylinder radius="0.006" length="0.0259"/></geometry></visual>
    <visual><origin xyz="0 0.0259 0"/><geometry><sphere radius="0.006"/></geometry></visual>
    <collision><origin xyz="0 0.01295 0" rpy="1.5708 0 0"/><geometry><cylinder radius="0.006" length="0.0259"/></geometry></collision>
    <collision><origin xyz="0 0.0259 0"/><geometry><sphere radius="0.006"/></geometry></collision>
  </link>
  <joint name="middle_pip" type="fixed"><parent link="middle_proximal"/><child link="middle_medial"/><origin xyz="0 0.0259 0" rpy="0 0 0"/></joint>
  <link name="middle_medial">
    <inertial><origin xyz="0 0.011 0"/><mass value="0.011"/><inertia ixx="3.09e-07" ixy="0" ixz="0" iyy="8.8e-08" iyz="0" izz="3.09e-07"/></inertial>
    <visual><origin xyz="0 0.011 0" rpy="1.5708 0 0"/><geometry><cylinder radius="0.006" length="0.022"/></geometry></visual>
    <visual><origin xyz="0 0.022 0"/><geometry><sphere radius="0.006"/></geometry></visual>
    <collision><origin xyz="0 0.011 0" rpy="1.5708 0 0"/><geometry><cylinder radius="0.006" length="0.022"/></geometry></collision>
    <collision><origin xyz="0 0.022 0"/><geometry><sphere radius="0.006"/></geometry></collision>
  </link>
  <joint name="middle_dip" type="fixed"><parent link="middle_medial"/><child link="middle_distal"/><origin xyz="0 0.022 0" rpy="0 0 0"/></joint>
  <link name="middle_distal">
    <inertial><origin xyz="0 0.0084 0"/><mass value="0.011"/><inertia ixx="2.24e-07" ixy="0" ixz="0" iyy="8.8e-08" iyz="0" izz="2.24e-07"/></inertial>
    <visual><origin xyz="0 0.0084 0" rpy="1.5708 0 0"/><geometry><cylinder radius="0.006" length="0.0168"/></geometry></visual>
    <visual><origin xyz="0 0.0168 0"/><geometry><sphere radius="0.006"/></geometry></visual>
    <collision><origin xyz="0 0.0084 0" rpy="1.5708 0 0"/><geometry><cylinder radius="0.006" length="0.0168"/></geometry></collision>
    <collision><origin xyz="0 0.0168 0"/><geometry><sphere radius="0.006"/></geometry></collision>
  </link>
  <joint name="middle_tip" type="fixed"><parent link="middle_distal"/><child link="middle_tip"/><origin xyz="0 0.0168 0" rpy="0 0 0"/></joint>
  <link name="middle_tip">
    <inertial><origin xyz="0 0 0"/><mass value="0.0001"/><inertia ixx="1e-09" ixy="0" ixz="0" iyy="1e-09" iyz="0" izz="1e-09"/></inertial>
  </link>
  <joint name="thumb_base" type="fixed"><parent link="palm"/><child link="thumb_base"/><origin xyz="-0.0235 -0.005 0" rpy="0 0 0"/></joint>
  <link name="thumb_base">
    <inertial><origin xyz="0 0 0"/><mass value="0.0001"/><inertia ixx="1e-09" ixy="0" ixz="0" iyy="1e-09" iyz="0" izz="1e-09"/></inertial>
  </link>
  <joint name="thumb_opposition" type="revolute"><parent link="thumb_base"/><child link="thumb_rotator"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 -1 0"/><limit lower="0" upper="2.26893" effort="10.0" velocity="100"/></joint>
  <link name="thumb_rotator">
    <inertial><origin xyz="0 0 0"/><mass value="0.0001"/><inertia ixx="1e-09" ixy="0" ixz="0" iyy="1e-09" iyz="0" izz="1e-09"/></inertial>
  </link>
  <joint name="thumb_aa" type="revolute"><parent link="thumb_rotator"/><child link="thumb_metacarpal"/><origin xyz="0 0 0" rpy="0 1.5708 0"/><axis xyz="0 0 1"/><limit lower="-0.261799" upper="0.261799" effort="10.0" velocity="100"/></joint>
  <link name="thumb_metacarpal">
    <inertial><origin xyz="0 0.01055 0"/><mass value="0.004"/><inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-08" iyz="0" izz="1e-07"/></inertial>
    <visual><origin xyz="0 0.01055 0" rpy="1.5708 0 0"/><geometry><cylinder radius="0.006" length="0.0211"/></geometry></visual>
    <visual><origin xyz="0 0.0211 0"/><geometry><sphere radius="0.006"/></geometry></visual>
    <collision><origin xyz="0 0.01055 0" rpy="1.5708 0 0"/><geometry><cylinder radius="0.006" length="0.0211"/></geometry></collision>
    <collision><origin xyz="0 0.0211 0"/><geometry><sphere radius="0.006"/></geometry></collision>
  </link>
  <joint name="thumb_mcp" type="revolute"><parent link="thumb_metacarpal"/><child link="thumb_proximal"/><origin xyz="0 0.0211 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="0" upper="1.5708" effort="10.0" velocity="100"/></joint>
  <link name="thumb_proximal">
    <inertial><origin xyz="0 0.013 0"/><mass value="0.012"/><inertia ixx="4.68e-07" ixy="0" ixz="0" iyy="9.6e-08" iyz="0" izz="4.68e-07"/></inertial>
    <visual><origin xyz="0 0.013 0" rpy="1.5708 0 0"/><geometry><cylinder radius="0.006" length="0.026"/></geometry></visual>
    <visual><origin xyz="0 0.026 0"/><geometry><sphere radius="0.006"/></geometry></visual>
    <collision><origin xyz="0 0.013 0" rpy="1.5708 0 0"/><geometry><cylinder radius="0.006" length="0.026"/></geometry></collision>
    <collision><origin xyz="0 0.026 0"/><geometry><sphere radius="0.006"/></geometry></collision>
  </link>
  <joint name="thumb_pip" type="revolute"><parent link="thumb_proximal"/><child link="thumb_medial"/><origin xyz="0 0.026 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="0" upper="1.5708" effort="10.0" velocity="100"/></joint>
  <link name="thumb_medial">
    <inertial><origin xyz="0 0.011 0"/><mass value="0.011"/><inertia ixx="3.09e-07" ixy="0" ixz="0" iyy="8.8e-08" iyz="0" izz="3.09e-07"/></inertial>
    <visual><origin xyz="0 0.011 0" rpy="1.5708 0 0"/><geometry><cylinder radius="0.006" length="0.022"/></geometry></visual>
    <visual><origin xyz="0 0.022 0"/><geometry><sphere radius="0.006"/></geometry></visual>
    <collision><origin xyz="0 0.011 0" rpy="1.5708 0 0"/><geometry><cylinder radius="0.006" length="0.022"/></geometry></collision>
    <collision><origin xyz="0 0.022 0"/><geometry><sphere radius="0.006"/></geometry></collision>
  </link>
  <joint name="thumb_dip" type="revolute"><parent link="thumb_medial"/><child link="thumb_distal"/><origin xyz="0 0.022 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="0" upper="1.5708" effort="10.0" velocity="100"/></joint>
  <link name="thumb_distal">
    <inertial><origin xyz="0 0.0084 0"/><mass value="0.011"/><inertia ixx="2.24e-07" ixy="0" ixz="0" iyy="8.8e-08" iyz="0" izz="2.24e-07"/></inertial>
    <visual><origin xyz="0 0.0084 0" rpy="1.5708 0 0"/><geometry><cylinder radius="0.006" length="0.0168"/></geometry></visual>
    <visual><origin xyz="0 0.0168 0"/><geometry><sphere radius="0.006"/></geometry></visual>
    <collision><origin xyz="0 0.0084 0" rpy="1.5708 0 0"/><geometry><cylinder radius="0.006" length="0.0168"/></geometry></collision>
    <collision><origin xyz="0 0.0168 0"/><geometry><sphere radius="0.006"/></geometry></collision>
  </link>
  <joint name="thumb_tip" type="fixed"><parent link="thumb_distal"/><child link="thumb_tip"/><origin xyz="0 0.0168 0" rpy="0 0 0"/></joint>
  <link name="thumb_tip">
    <inertial><origin xyz="0 0 0"/><mass value="0.0001"/><inertia ixx="1e-09" ixy="0" ixz="0" iyy="1e-09" iyz="0" izz="1e-09"/></inertial>
  </link>
</robot>

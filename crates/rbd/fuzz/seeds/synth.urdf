<?xml version="1.0"?>
<!-- Synthetic test robot for osid-rbd: revolute joints with non-axis-aligned axes, continuous,
     prismatic and fixed joints (with massive fixed children), a massless moving link carrying a
     massive child, off-diagonal and rotated inertias, rotated joint origins. -->
<robot name="synth">
  <link name="base">
    <inertial><origin xyz="0.02 -0.01 0.05" rpy="0.1 0.2 0.3"/><mass value="4.0"/>
      <inertia ixx="0.05" ixy="0.002" ixz="-0.001" iyy="0.04" iyz="0.003" izz="0.03"/></inertial>
  </link>
  <link name="arm1">
    <inertial><origin xyz="0.0 0.0 0.15" rpy="0.3 -0.2 0.1"/><mass value="1.2"/>
      <inertia ixx="0.012" ixy="0.001" ixz="0.0005" iyy="0.011" iyz="-0.0007" izz="0.002"/></inertial>
  </link>
  <link name="arm2">
    <inertial><origin xyz="0.05 0.01 0.1"/><mass value="0.8"/>
      <inertia ixx="0.006" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.001"/></inertial>
  </link>
  <link name="tool">
    <inertial><origin xyz="0.0 0.03 0.02"/><mass value="0.3"/>
      <inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0003" iyz="0" izz="0.0002"/></inertial>
  </link>
  <link name="tip"/>
  <link name="slider">
    <inertial><origin xyz="0.01 0 0"/><mass value="0.6"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/></inertial>
  </link>
  <link name="slider_mass">
    <inertial><origin xyz="0 0.04 0" rpy="0.5 0 0"/><mass value="0.7"/>
      <inertia ixx="0.0015" ixy="0.0001" ixz="0" iyy="0.001" iyz="0" izz="0.0012"/></inertial>
  </link>
  <link name="wheel">
    <inertial><origin xyz="0 0 0.01"/><mass value="0.5"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.0018"/></inertial>
  </link>
  <link name="gimbal"/>
  <link name="payload">
    <inertial><origin xyz="0.1 0 -0.05" rpy="0 0.4 0"/><mass value="1.5"/>
      <inertia ixx="0.01" ixy="0" ixz="0.001" iyy="0.02" iyz="0" izz="0.015"/></inertial>
  </link>
  <joint name="a_shoulder" type="revolute">
    <parent link="base"/><child link="arm1"/>
    <origin xyz="0.1 0.05 0.2" rpy="0.2 -0.1 0.4"/>
    <axis xyz="0.3 -0.5 0.8"/>
    <limit lower="-2.5" upper="2.0" effort="50" velocity="4"/>
  </joint>
  <joint name="b_elbow" type="continuous">
    <parent link="arm1"/><child link="arm2"/>
    <origin xyz="0 0.02 0.3" rpy="-0.3 0.1 0"/>
    <axis xyz="1 1 0"/>
    <limit effort="30" velocity="5"/>
  </joint>
  <joint name="c_tool_mount" type="fixed">
    <parent link="arm2"/><child link="tool"/>
    <origin xyz="0.02 0 0.2" rpy="0 0.5 -0.2"/>
  </joint>
  <joint name="d_tip" type="fixed">
    <parent link="tool"/><child link="tip"/>
    <origin xyz="0 0 0.05"/>
  </joint>
  <joint name="e_slide" type="prismatic">
    <parent link="base"/><child link="slider"/>
    <origin xyz="-0.1 0 0.05" rpy="0 0 0.7"/>
    <axis xyz="0.2 0.9 -0.4"/>
    <limit lower="-0.2" upper="0.3" effort="100" velocity="1"/>
  </joint>
  <joint name="f_slider_mass" type="fixed">
    <parent link="slider"/><child link="slider_mass"/>
    <origin xyz="0 0.05 0.02" rpy="0.3 0.2 0.1"/>
  </joint>
  <joint name="g_wheel" type="continuous">
    <parent link="slider_mass"/><child link="wheel"/>
    <origin xyz="0.03 0 0" rpy="1.57 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="h_gimbal" type="revolute">
    <parent link="base"/><child link="gimbal"/>
    <origin xyz="0 -0.1 -0.05" rpy="0 0 -0.5"/>
    <axis xyz="-0.6 0.0 0.8"/>
    <limit lower="-1.5" upper="1.5" effort="20" velocity="3"/>
  </joint>
  <joint name="i_payload" type="revolute">
    <parent link="gimbal"/><child link="payload"/>
    <origin xyz="0 -0.05 0"/>
    <axis xyz="0.1 0.99 0.05"/>
    <limit lower="-1.2" upper="1.2" effort="20" velocity="3"/>
  </joint>
</robot>

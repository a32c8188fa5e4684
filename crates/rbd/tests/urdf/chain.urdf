<?xml version="1.0"?>
<!-- A fixed-base arm: the root link is welded to a world link by a fixed joint; a massive fixed
     child at the end; non-axis-aligned axes. -->
<robot name="chain">
  <link name="world"/>
  <link name="pedestal">
    <inertial><origin xyz="0 0 0.1"/><mass value="3"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="l1">
    <inertial><origin xyz="0 0 0.2" rpy="0.1 0 0"/><mass value="1"/>
      <inertia ixx="0.01" ixy="0.001" ixz="0" iyy="0.01" iyz="0" izz="0.001"/></inertial>
  </link>
  <link name="l2">
    <inertial><origin xyz="0.1 0 0.1"/><mass value="0.8"/>
      <inertia ixx="0.004" ixy="0" ixz="0.0003" iyy="0.005" iyz="0" izz="0.002"/></inertial>
  </link>
  <link name="l3">
    <inertial><origin xyz="0 0.02 0.05"/><mass value="0.4"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.0005"/></inertial>
  </link>
  <link name="hand">
    <inertial><origin xyz="0 0 0.04"/><mass value="0.5"/>
      <inertia ixx="0.0008" ixy="0" ixz="0" iyy="0.0008" iyz="0" izz="0.0004"/></inertial>
  </link>
  <joint name="weld" type="fixed"><parent link="world"/><child link="pedestal"/><origin xyz="0 0 0.5" rpy="0 0 0.3"/></joint>
  <joint name="j1" type="revolute"><parent link="pedestal"/><child link="l1"/><origin xyz="0 0 0.2"/>
    <axis xyz="0 0.6 0.8"/><limit lower="-3" upper="3" effort="10" velocity="3"/></joint>
  <joint name="j2" type="prismatic"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.4" rpy="0.2 0.3 0"/>
    <axis xyz="1 -1 0.5"/><limit lower="-0.1" upper="0.2" effort="10" velocity="1"/></joint>
  <joint name="j3" type="continuous"><parent link="l2"/><child link="l3"/><origin xyz="0.2 0 0.1"/>
    <axis xyz="0.3 0.3 -0.9"/></joint>
  <joint name="j4" type="fixed"><parent link="l3"/><child link="hand"/><origin xyz="0 0 0.1" rpy="0.4 0 0"/></joint>
</robot>

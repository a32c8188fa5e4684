<?xml version="1.0"?>
<!-- A small fixed-base 4-dof arm for the native-vs-rapier cross-check (hanging down from 1 m; axes z, y, y, x; one
     joint origin with a non-trivial rpy; off-axis CoMs and full inertia tensors). -->
<robot name="arm3">
  <link name="base"/>
  <link name="l1">
    <inertial><origin xyz="0.01 0.0 0.1"/><mass value="2.0"/>
      <inertia ixx="0.02" iyy="0.021" izz="0.004" ixy="0.001" ixz="0.0" iyz="0.0005"/></inertial>
    <collision><origin xyz="0 0 0.1"/><geometry><cylinder radius="0.04" length="0.2"/></geometry></collision>
  </link>
  <link name="l2">
    <inertial><origin xyz="0.0 0.01 0.15"/><mass value="1.5"/>
      <inertia ixx="0.012" iyy="0.0125" izz="0.002" ixy="0.0" ixz="0.0008" iyz="0.0"/></inertial>
    <collision><origin xyz="0 0 0.15"/><geometry><box size="0.05 0.05 0.3"/></geometry></collision>
  </link>
  <link name="l3">
    <inertial><origin xyz="0.0 0.0 0.12"/><mass value="1.0"/>
      <inertia ixx="0.006" iyy="0.0062" izz="0.001" ixy="0.0002" ixz="0.0" iyz="0.0"/></inertial>
    <collision><origin xyz="0 0 0.12"/><geometry><capsule radius="0.03" length="0.18"/></geometry></collision>
  </link>
  <link name="l4">
    <inertial><origin xyz="0.02 0.0 0.05"/><mass value="0.5"/>
      <inertia ixx="0.001" iyy="0.0012" izz="0.0006" ixy="0.0" ixz="0.0001" iyz="0.0"/></inertial>
    <collision><origin xyz="0 0 0.05"/><geometry><sphere radius="0.04"/></geometry></collision>
  </link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0 0 1.0" rpy="3.14159 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="50" velocity="10"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.2" rpy="0.2 0 0.1"/>
    <axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="50" velocity="10"/></joint>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/><origin xyz="0 0 0.3"/>
    <axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="50" velocity="10"/></joint>
  <joint name="j4" type="revolute"><parent link="l3"/><child link="l4"/><origin xyz="0 0 0.24"/>
    <axis xyz="1 0 0"/><limit lower="-3" upper="3" effort="50" velocity="10"/></joint>
</robot>

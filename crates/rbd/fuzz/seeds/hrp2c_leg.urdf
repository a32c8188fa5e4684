<?xml version="1.0"?>
<robot name="hrp2c_leg">
<link name="BODY">
 <inertial>
 <origin xyz="-0.02239 0 0.14641"/>
 <mass value="9.2"/>
 <inertia ixx="0.13625" ixy="0" ixz="-0.01982" iyy="0.12968" iyz="0" izz="0.09156"/></inertial></link>
<link name="LLEG_LINK1">
 <inertial>
 <mass value="1"/>
 <inertia ixx="0.00106" ixy="0" ixz="0" iyy="0.00136" iyz="0" izz="0.00136"/></inertial></link>
<link name="LLEG_LINK2">
 <inertial>
 <origin xyz="0 0 -0.15"/>
 <mass value="4"/>
 <inertia ixx="0.02253" ixy="0" ixz="0" iyy="0.02323" iyz="0" izz="0.00736"/></inertial></link>
<link name="LLEG_LINK3">
 <inertial>
 <origin xyz="0 0 -0.14"/>
 <mass value="2.2"/>
 <inertia ixx="0.01204" ixy="0" ixz="0" iyy="0.01239" iyz="0" izz="0.00331"/></inertial></link>
<link name="LLEG_LINK4">
 <inertial>
 <mass value="0.7"/>
 <inertia ixx="0.00042" ixy="0" ixz="0" iyy="0.00042" iyz="0" izz="0.00042"/></inertial></link>
<link name="LLEG_LINK5">
 <inertial>
 <origin xyz="0.00642 0.00642 -0.07071"/>
 <mass value="1.4"/>
 <inertia ixx="0.00234" ixy="-7.71428e-05" ixz="0.00021" iyy="0.00454" iyz="0.00021" izz="0.00505"/></inertial></link>
<joint name="LLEG_JOINT0" type="revolute">
 <parent link="BODY"/>
 <child link="LLEG_LINK0"/>
 <origin xyz="0 0.06 0"/>
 <axis xyz="0 0 1"/>
 <limit lower="-0.52359" upper="0.78539" effort="100" velocity="4"/>
 </joint>
<joint name="LLEG_JOINT1" type="revolute">
 <parent link="LLEG_LINK0"/>
 <child link="LLEG_LINK1"/>
 <axis xyz="1 0 0"/>
 <limit lower="-0.34906" upper="0.61086" effort="200" velocity="4"/>
 </joint>
<joint name="LLEG_JOINT2" type="revolute">
 <parent link="LLEG_LINK1"/>
 <child link="LLEG_LINK2"/>
 <axis xyz="0 1 0"/>
 <limit lower="-2.18166" upper="0.73303" effort="250" velocity="5"/>
 </joint>
<joint name="LLEG_JOINT3" type="revolute">
 <parent link="LLEG_LINK2"/>
 <child link="LLEG_LINK3"/>
 <origin xyz="0 0 -0.3"/>
 <axis xyz="0 1 0"/>
 <limit lower="-0.03490" upper="2.61799" effort="300" velocity="5"/>
 </joint>
<joint name="LLEG_JOINT4" type="revolute">
 <parent link="LLEG_LINK3"/>
 <child link="LLEG_LINK4"/>
 <origin xyz="0 0 -0.3"/>
 <axis xyz="0 1 0"/>
 <limit lower="-1.30899" upper="0.73303" effort="200" velocity="5"/>
 </joint>
<joint name="LLEG_JOINT5" type="revolute">
 <parent link="LLEG_LINK4"/>
 <child link="LLEG_LINK5"/>
 <axis xyz="1 0 0"/>
 <limit lower="-0.61086" upper="0.34906" effort="150" velocity="4"/>
 </joint>
<joint name="l_sole_joint" type="fixed">
 <parent link="LLEG_LINK5"/>
 <child link="l_sole"/>
 <origin xyz="0.015 0.015 -0.105"/>
 </joint>
</robot>

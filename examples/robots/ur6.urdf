<?xml version="1.0"?>
<robot name="ur6">
  <!-- A 6-joint arm with the UR5 published link lengths and a non-spherical wrist (joint limits narrowed to +-170 deg); no geometry or inertia. -->
  <link name="base"/>
  <link name="l1"/>
  <link name="l2"/>
  <link name="l3"/>
  <link name="l4"/>
  <link name="l5"/>
  <link name="l6"/>
  <link name="tool"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0 0 0.089159" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-2.9671" upper="2.9671" effort="100" velocity="2"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0.13585 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2.9671" upper="2.9671" effort="100" velocity="2"/></joint>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/><origin xyz="0 -0.1197 0.425" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2.9671" upper="2.9671" effort="100" velocity="2"/></joint>
  <joint name="j4" type="revolute"><parent link="l3"/><child link="l4"/><origin xyz="0 0 0.39225" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2.9671" upper="2.9671" effort="100" velocity="2"/></joint>
  <joint name="j5" type="revolute"><parent link="l4"/><child link="l5"/><origin xyz="0 0.093 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-2.9671" upper="2.9671" effort="100" velocity="2"/></joint>
  <joint name="j6" type="revolute"><parent link="l5"/><child link="l6"/><origin xyz="0 0 0.09465" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2.9671" upper="2.9671" effort="100" velocity="2"/></joint>
  <joint name="tool_joint" type="fixed"><parent link="l6"/><child link="tool"/><origin xyz="0 0.0823 0" rpy="0 0 0"/></joint>
</robot>

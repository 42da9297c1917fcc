<?xml version="1.0"?>
<robot name="iiwa7">
  <!-- A 7-joint arm with the KUKA LBR iiwa 14 R820 published link lengths and joint limits, a tool point 0.1 m beyond the flange; no geometry or inertia. -->
  <link name="base"/>
  <link name="l1"/>
  <link name="l2"/>
  <link name="l3"/>
  <link name="l4"/>
  <link name="l5"/>
  <link name="l6"/>
  <link name="l7"/>
  <link name="tool"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0 0 0.36" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-2.9671" upper="2.9671" effort="100" velocity="2"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2.0944" upper="2.0944" effort="100" velocity="2"/></joint>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/><origin xyz="0 0 0.42" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-2.9671" upper="2.9671" effort="100" velocity="2"/></joint>
  <joint name="j4" type="revolute"><parent link="l3"/><child link="l4"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2.0944" upper="2.0944" effort="100" velocity="2"/></joint>
  <joint name="j5" type="revolute"><parent link="l4"/><child link="l5"/><origin xyz="0 0 0.4" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-2.9671" upper="2.9671" effort="100" velocity="2"/></joint>
  <joint name="j6" type="revolute"><parent link="l5"/><child link="l6"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2.0944" upper="2.0944" effort="100" velocity="2"/></joint>
  <joint name="j7" type="revolute"><parent link="l6"/><child link="l7"/><origin xyz="0 0 0.126" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-3.0543" upper="3.0543" effort="100" velocity="2"/></joint>
  <joint name="tool_joint" type="fixed"><parent link="l7"/><child link="tool"/><origin xyz="0 0 0.1" rpy="0 0 0"/></joint>
</robot>

<?xml version="1.0"?>
<!-- Staubli RX130B: kinematics for darwin (base_link -> link_6 = flange).
     Written for this project from published facts: shoulder 0.550 m, upper arm 0.625 m, forearm 0.625 m, wrist to flange 0.110 m, no J1-J2 or lateral offset, limits (shared/docs/ROBOTS.md). Velocities are the RX160 figures (same family; the RX130B ones are not published): conservative. Efforts unknown (0).
     All joint-origin rotations are zero: at q = 0 the arm points up.
     Units: m, rad, rad/s, N m. No inertials: darwin needs kinematics. -->
<robot name="staubli_rx130b">
  <link name="base_link"/>
  <link name="link_1"/>
  <joint name="joint_1" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0 0 0.55" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.792526803" upper="2.792526803" velocity="3.490658504" effort="0"/>
  </joint>
  <link name="link_2"/>
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.399827721" upper="2.399827721" velocity="3.490658504" effort="0"/>
  </joint>
  <link name="link_3"/>
  <joint name="joint_3" type="revolute">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="0 0 0.625" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.617993878" upper="2.617993878" velocity="4.450589593" effort="0"/>
  </joint>
  <link name="link_4"/>
  <joint name="joint_4" type="revolute">
    <parent link="link_3"/>
    <child link="link_4"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-4.71238898" upper="4.71238898" velocity="5.497787144" effort="0"/>
  </joint>
  <link name="link_5"/>
  <joint name="joint_5" type="revolute">
    <parent link="link_4"/>
    <child link="link_5"/>
    <origin xyz="0 0 0.625" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.832595715" upper="2.094395102" velocity="6.283185307" effort="0"/>
  </joint>
  <link name="link_6"/>
  <joint name="joint_6" type="revolute">
    <parent link="link_5"/>
    <child link="link_6"/>
    <origin xyz="0 0 0.11" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-4.71238898" upper="4.71238898" velocity="15.184364492" effort="0"/>
  </joint>
</robot>

<?xml version="1.0"?>
<!-- Staubli TX90L: kinematics for darwin (base_link -> link_6 = flange).
     Written for this project from published facts: joint layout, a2 = 0.500 m, d4 = 0.550 m, limits, velocities and efforts as collected in shared/docs/ROBOTS.md (Staubli data sheet, ROS-Industrial description). Tool point at q = 0: (0.05, 0.05, 1.628) m.
     All joint-origin rotations are zero: at q = 0 the arm points up.
     Units: m, rad, rad/s, N m. No inertials: darwin needs kinematics. -->
<robot name="staubli_tx90l">
  <link name="base_link"/>
  <link name="link_1"/>
  <joint name="joint_1" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0 0 0.478" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592654" upper="3.141592654" velocity="6.981317008" effort="318"/>
  </joint>
  <link name="link_2"/>
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0.05 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.268928028" upper="2.574360647" velocity="6.806784083" effort="130"/>
  </joint>
  <link name="link_3"/>
  <joint name="joint_3" type="revolute">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="0 0.05 0.5" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.530727415" upper="2.530727415" velocity="7.330382858" effort="65"/>
  </joint>
  <link name="link_4"/>
  <joint name="joint_4" type="revolute">
    <parent link="link_3"/>
    <child link="link_4"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-4.71238898" upper="4.71238898" velocity="9.424777961" effort="34"/>
  </joint>
  <link name="link_5"/>
  <joint name="joint_5" type="revolute">
    <parent link="link_4"/>
    <child link="link_5"/>
    <origin xyz="0 0 0.55" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.00712864" upper="2.443460953" velocity="8.290313947" effort="29"/>
  </joint>
  <link name="link_6"/>
  <joint name="joint_6" type="revolute">
    <parent link="link_5"/>
    <child link="link_6"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-4.71238898" upper="4.71238898" velocity="13.264502315" effort="11"/>
  </joint>
</robot>

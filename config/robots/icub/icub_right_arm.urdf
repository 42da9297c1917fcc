<?xml version="1.0"?>
<!-- iCub v2 torso + right arm (10 DOF) for darwin: root_link -> r_hand (palm).
     Written for this project from the standard DH table of shared/docs/ROBOTS.md
     (iCub kinematics documentation): H_i = Rz(q_i + offset_i) Tz(D_i) Tx(A_i) Rx(alpha_i),
     base rotation rows (0,-1,0), (0,0,-1), (1,0,0). Each joint rotates about z of
     DH frame i-1; the fixed part of H_i (offset, D, A, alpha) is the origin of the
     next joint, so q = 0 here is q = 0 in the DH table. Velocities: no physical limits
     are published (firmware cap 1000 deg/s); darwin uses a conservative 100 deg/s.
     Efforts unknown (0). Units: m, rad. -->
<robot name="icub_right_arm">
  <link name="root_link"/>
  <link name="torso_pitch_link"/>
  <joint name="torso_pitch" type="revolute">
    <parent link="root_link"/>
    <child link="torso_pitch_link"/>
    <origin xyz="0 0 0" rpy="0 -1.570796327 1.570796327"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.383972435" upper="1.466076572" velocity="1.745329252" effort="0"/>
  </joint>
  <link name="torso_roll_link"/>
  <joint name="torso_roll" type="revolute">
    <parent link="torso_pitch_link"/>
    <child link="torso_roll_link"/>
    <origin xyz="0.032 0 0" rpy="1.570796327 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.680678408" upper="0.680678408" velocity="1.745329252" effort="0"/>
  </joint>
  <link name="torso_yaw_link"/>
  <joint name="torso_yaw" type="revolute">
    <parent link="torso_roll_link"/>
    <child link="torso_yaw_link"/>
    <origin xyz="0 0 -0.0055" rpy="1.570796327 0 -1.570796327"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.029744259" upper="1.029744259" velocity="1.745329252" effort="0"/>
  </joint>
  <link name="r_shoulder_pitch_link"/>
  <joint name="r_shoulder_pitch" type="revolute">
    <parent link="torso_yaw_link"/>
    <child link="r_shoulder_pitch_link"/>
    <origin xyz="0.006047229 0.022568567 -0.1433" rpy="1.570796327 0 -1.832595715"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.666789436" upper="0.087266463" velocity="1.745329252" effort="0"/>
  </joint>
  <link name="r_shoulder_roll_link"/>
  <joint name="r_shoulder_roll" type="revolute">
    <parent link="r_shoulder_pitch_link"/>
    <child link="r_shoulder_roll_link"/>
    <origin xyz="0 0 -0.10774" rpy="1.570796327 0 -1.570796327"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="2.806489437" velocity="1.745329252" effort="0"/>
  </joint>
  <link name="r_shoulder_yaw_link"/>
  <joint name="r_shoulder_yaw" type="revolute">
    <parent link="r_shoulder_roll_link"/>
    <child link="r_shoulder_yaw_link"/>
    <origin xyz="0 0 0" rpy="-1.570796327 0 -1.570796327"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.645771823" upper="1.745329252" velocity="1.745329252" effort="0"/>
  </joint>
  <link name="r_elbow_link"/>
  <joint name="r_elbow" type="revolute">
    <parent link="r_shoulder_yaw_link"/>
    <child link="r_elbow_link"/>
    <origin xyz="0.003882286 0.014488887 -0.15228" rpy="-1.570796327 0 -1.832595715"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.095993109" upper="1.850049007" velocity="1.745329252" effort="0"/>
  </joint>
  <link name="r_wrist_prosup_link"/>
  <joint name="r_wrist_prosup" type="revolute">
    <parent link="r_elbow_link"/>
    <child link="r_wrist_prosup_link"/>
    <origin xyz="0.015 0 0" rpy="1.570796327 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.872664626" upper="0.872664626" velocity="1.745329252" effort="0"/>
  </joint>
  <link name="r_wrist_pitch_link"/>
  <joint name="r_wrist_pitch" type="revolute">
    <parent link="r_wrist_prosup_link"/>
    <child link="r_wrist_pitch_link"/>
    <origin xyz="0 0 -0.1413" rpy="1.570796327 0 -1.570796327"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.134464014" upper="0.174532925" velocity="1.745329252" effort="0"/>
  </joint>
  <link name="r_wrist_yaw_link"/>
  <joint name="r_wrist_yaw" type="revolute">
    <parent link="r_wrist_pitch_link"/>
    <child link="r_wrist_yaw_link"/>
    <origin xyz="0 0 0" rpy="1.570796327 0 1.570796327"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.436332313" upper="0.436332313" velocity="1.745329252" effort="0"/>
  </joint>
  <link name="r_hand"/>
  <joint name="r_hand_fixed" type="fixed">
    <parent link="r_wrist_yaw_link"/>
    <child link="r_hand"/>
    <origin xyz="-0.0625 0 0.02598" rpy="0 0 3.141592654"/>
  </joint>
</robot>

<?xml version="1.0"?>
<!--
  Copyright 2026 The planar2dof_sim Authors

  Licensed under the Apache License, Version 2.0 (the "License");
  you may not use this file except in compliance with the License.
  You may obtain a copy of the License at

      http://www.apache.org/licenses/LICENSE-2.0

  Unless required by applicable law or agreed to in writing, software
  distributed under the License is distributed on an "AS IS" BASIS,
  WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
  See the License for the specific language governing permissions and
  limitations under the License.
-->
<!--
  A six-joint 3-D serial arm for the physics tests (test/test_urdf_reader.py).

  world is the root; base_link, fixed to it, is ground. Six revolute joints (joint6
  continuous) with axes z, y, (0 1 1)/sqrt(2), x, y, z; joint origins offset in several
  directions, some rotated. Every moving link has an inertial whose origin is offset from
  the link frame and rotated, with a full (non-diagonal) inertia tensor: the principal
  moments of a uniform box, turned by a random rotation. sensor_link, with its own
  inertial, is fixed to link3 (merged into it); tool0 at the end is the tip. joint4 has no
  <limit>. link5's visual is a mesh (only its kind matters: it is read as the
  inertia-equivalent box).
-->
<robot name="six_joint_arm">
  <material name="grey">
    <color rgba="0.6 0.6 0.6 1"/>
  </material>
  <material name="orange">
    <color rgba="1.0 0.5 0.1 1"/>
  </material>

  <link name="world"/>
  <joint name="world_joint" type="fixed">
    <parent link="world"/>
    <child link="base_link"/>
    <origin xyz="0 0 0.02" rpy="0 0 0"/>
  </joint>

  <link name="base_link">
    <visual>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry><box size="0.2 0.2 0.05"/></geometry>
      <material name="grey"/>
    </visual>
    <inertial>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <mass value="5.0"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.03"/>
    </inertial>
  </link>

  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="50" velocity="3"/>
  </joint>

  <link name="link1">
    <visual>
      <origin xyz="0 0 0.075" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.15"/></geometry>
      <material name="orange"/>
    </visual>
    <inertial>
      <origin xyz="0.01 -0.005 0.07" rpy="0.1 0.2 0.3"/>
      <mass value="3.0"/>
      <inertia ixx="0.0124699" ixy="0.00109799" ixz="0.00107732"
               iyy="0.0119359" iyz="-0.00273623" izz="0.0077942"/>
    </inertial>
  </link>

  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.02 0.05 0.15" rpy="0.1 0 0.2"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="50" velocity="3"/>
  </joint>

  <link name="link2">
    <visual>
      <origin xyz="0.15 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.04" length="0.3"/></geometry>
      <material name="grey"/>
    </visual>
    <inertial>
      <origin xyz="0.15 0.01 -0.01" rpy="-0.2 0.05 0.4"/>
      <mass value="2.5"/>
      <inertia ixx="0.0242523" ixy="0.00157785" ixz="0.00722916"
               iyy="0.0264198" iyz="-0.00486049" izz="0.00720293"/>
    </inertial>
  </link>

  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.3 -0.02 0.05" rpy="0 0.3 0"/>
    <axis xyz="0 1 1"/>
    <limit lower="-2.5" upper="2.5" effort="50" velocity="3"/>
  </joint>

  <link name="link3">
    <visual>
      <origin xyz="0.12 0 0" rpy="0 0 0"/>
      <geometry><box size="0.25 0.06 0.05"/></geometry>
      <material name="orange"/>
    </visual>
    <inertial>
      <origin xyz="0.12 -0.01 0.015" rpy="0.3 -0.1 0.25"/>
      <mass value="2.0"/>
      <inertia ixx="0.0155064" ixy="-0.0020154" ixz="-5.59835e-06"
               iyy="0.00172242" iyz="-0.000497068" izz="0.0156045"/>
    </inertial>
  </link>

  <joint name="sensor_joint" type="fixed">
    <parent link="link3"/>
    <child link="sensor_link"/>
    <origin xyz="0.1 0.03 -0.04" rpy="0.4 -0.2 0.7"/>
  </joint>

  <link name="sensor_link">
    <visual>
      <origin xyz="0.01 0 0" rpy="0 0 0.5"/>
      <geometry><box size="0.05 0.04 0.03"/></geometry>
      <material name="sensor_blue"><color rgba="0.1 0.3 0.9 1"/></material>
    </visual>
    <inertial>
      <origin xyz="0.01 0.005 -0.002" rpy="0.6 0.1 -0.3"/>
      <mass value="0.4"/>
      <inertia ixx="0.000119722" ixy="-2.37806e-05" ixz="2.13698e-06"
               iyy="0.000102194" iyz="8.23712e-06" izz="0.000111417"/>
    </inertial>
  </link>

  <joint name="joint4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0.25 0.01 0.02" rpy="0 0 -0.3"/>
    <axis xyz="1 0 0"/>
  </joint>

  <link name="link4">
    <visual>
      <origin xyz="0.05 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.035" length="0.1"/></geometry>
      <material name="grey"/>
    </visual>
    <inertial>
      <origin xyz="0.05 0.004 -0.003" rpy="0.2 0.3 -0.1"/>
      <mass value="1.2"/>
      <inertia ixx="0.00204417" ixy="-7.80194e-05" ixz="8.13656e-05"
               iyy="0.00101173" iyz="-7.55706e-05" izz="0.00182409"/>
    </inertial>
  </link>

  <joint name="joint5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0.1 0 0.03" rpy="0.2 0.1 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="20" velocity="4"/>
  </joint>

  <link name="link5">
    <visual>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <geometry><mesh filename="package://nowhere/x.stl" scale="0.001 0.001 0.001"/></geometry>
      <material name="orange"/>
    </visual>
    <inertial>
      <origin xyz="0.003 -0.002 0.04" rpy="-0.3 0.2 0.1"/>
      <mass value="0.8"/>
      <inertia ixx="0.000711176" ixy="-7.28159e-05" ixz="0.000146139"
               iyy="0.000908347" iyz="0.000157611" izz="0.000700476"/>
    </inertial>
  </link>

  <joint name="joint6" type="continuous">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0 0.04 0.08" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="10" velocity="6"/>
  </joint>

  <link name="link6">
    <visual>
      <origin xyz="0 0 0.015" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.03"/></geometry>
      <material name="grey"/>
    </visual>
    <inertial>
      <origin xyz="0.001 0.002 0.015" rpy="0.5 -0.4 0.2"/>
      <mass value="0.3"/>
      <inertia ixx="6.99655e-05" ixy="-8.64291e-06" ixz="4.61141e-07"
               iyy="7.2506e-05" iyz="-5.33867e-07" izz="6.25285e-05"/>
    </inertial>
  </link>

  <joint name="tool0_joint" type="fixed">
    <parent link="link6"/>
    <child link="tool0"/>
    <origin xyz="0.01 0 0.05" rpy="0 0 0"/>
  </joint>

  <link name="tool0"/>
</robot>

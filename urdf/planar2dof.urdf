<?xml version="1.0"?>
<!-- Written by `python -m planar2dof_sim.urdf` from the parameter defaults. -->
<robot name="planar2dof">
  <link name="world" />
  <link name="link1">
    <visual>
      <origin xyz="0.05 0.0 0.0" rpy="0.0 1.5707963267948966 0.0" />
      <geometry>
        <cylinder radius="0.05" length="0.1" />
      </geometry>
    </visual>
    <collision>
      <origin xyz="0.05 0.0 0.0" rpy="0.0 1.5707963267948966 0.0" />
      <geometry>
        <cylinder radius="0.05" length="0.1" />
      </geometry>
    </collision>
    <inertial>
      <origin xyz="0.05 0.0 0.0" rpy="0.0 0.0 0.0" />
      <mass value="1.0" />
      <inertia ixx="0.0012500000000000002" iyy="0.0014583333333333334" izz="0.0014583333333333334" ixy="0" ixz="0" iyz="0" />
    </inertial>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="world" />
    <child link="link1" />
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0" />
    <axis xyz="0 0 1" />
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="5.0" velocity="10" />
  </joint>
  <link name="link2">
    <visual>
      <origin xyz="0.05 0.0 0.0" rpy="0.0 1.5707963267948966 0.0" />
      <geometry>
        <cylinder radius="0.02" length="0.1" />
      </geometry>
    </visual>
    <collision>
      <origin xyz="0.05 0.0 0.0" rpy="0.0 1.5707963267948966 0.0" />
      <geometry>
        <cylinder radius="0.02" length="0.1" />
      </geometry>
    </collision>
    <inertial>
      <origin xyz="0.05 0.0 0.0" rpy="0.0 0.0 0.0" />
      <mass value="0.1" />
      <inertia ixx="2e-05" iyy="9.333333333333334e-05" izz="9.333333333333334e-05" ixy="0" ixz="0" iyz="0" />
    </inertial>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1" />
    <child link="link2" />
    <origin xyz="0.1 0.0 0.0" rpy="0.0 0.0 0.0" />
    <axis xyz="0 0 1" />
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="2.0" velocity="10" />
  </joint>
  <link name="tool0" />
  <joint name="tool0_fixed" type="fixed">
    <parent link="link2" />
    <child link="tool0" />
    <origin xyz="0.1 0.0 0.0" rpy="0.0 0.0 0.0" />
  </joint>
</robot>

<?xml version="1.0"?>
<!-- biomech passive walker 'simplest', generator version 2.
     l = 1.0 m, M = 1.0 kg, m = 1e-08 kg, a = 0.0 m, b = 1.0 m, I_leg = 0.0 kg m^2.
     Slope frame: x down the slope, y left, z slope normal; gravity g (sin gamma, 0, -cos gamma)
     is set by the simulator. Sources: Garcia et al. 1998 (simplest), Goswami et al. 1998 (compass). -->
<robot name="walker_simplest">
  <link name="slope"/>
  <joint name="stance_pivot" type="revolute">
    <parent link="slope"/>
    <child link="stance_leg"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="100"/>
  </joint>
  <link name="stance_leg">
    <visual name="stance_leg_visual">
      <origin xyz="0 0 0.5" rpy="0 0 0"/>
      <geometry><cylinder radius="0.015" length="1.0"/></geometry>
      <material name="stance_leg_visual_material"><color rgba="0.25 0.45 0.75 1.0"/></material>
    </visual>
  </link>
  <joint name="stance_foot_fixed" type="fixed">
    <parent link="stance_leg"/>
    <child link="stance_foot"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="stance_foot">
    <inertial>
      <origin xyz="0 0 0.0" rpy="0 0 0"/>
      <mass value="1e-08"/>
      <inertia ixx="0.0" ixy="0" ixz="0" iyy="0.0" iyz="0" izz="0.0"/>
    </inertial>
  </link>
  <joint name="hip_mass_fixed" type="fixed">
    <parent link="stance_leg"/>
    <child link="hip_mass"/>
    <origin xyz="0 0 1.0" rpy="0 0 0"/>
  </joint>
  <link name="hip_mass">
    <inertial>
      <origin xyz="0 0 0.0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0" ixy="0" ixz="0" iyy="0.0" iyz="0" izz="0.0"/>
    </inertial>
    <visual name="hip_visual">
      <origin xyz="0 0 0.0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
      <material name="hip_visual_material"><color rgba="0.8 0.2 0.2 1.0"/></material>
    </visual>
  </link>
  <joint name="hip" type="revolute">
    <parent link="stance_leg"/>
    <child link="swing_leg"/>
    <origin xyz="0 0 1.0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="100"/>
  </joint>
  <link name="swing_leg">
    <visual name="swing_leg_visual">
      <origin xyz="0 0 -0.5" rpy="0 0 0"/>
      <geometry><cylinder radius="0.015" length="1.0"/></geometry>
      <material name="swing_leg_visual_material"><color rgba="0.25 0.45 0.75 1.0"/></material>
    </visual>
  </link>
  <joint name="swing_foot_fixed" type="fixed">
    <parent link="swing_leg"/>
    <child link="swing_foot"/>
    <origin xyz="0 0 -1.0" rpy="0 0 0"/>
  </joint>
  <link name="swing_foot">
    <inertial>
      <origin xyz="0 0 0.0" rpy="0 0 0"/>
      <mass value="1e-08"/>
      <inertia ixx="0.0" ixy="0" ixz="0" iyy="0.0" iyz="0" izz="0.0"/>
    </inertial>
  </link>
</robot>

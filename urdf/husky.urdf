<?xml version="1.0"?>
<!-- A Husky-like skid-steer base built from primitive shapes, with Husky's dimensions:
     overall 0.99 x 0.67 m, four wheels of radius 0.165 m and width 0.114 m, track 0.555 m,
     wheelbase 0.512 m, 50 kg in all. base_link sits at axle height (0.165 m above ground),
     x forward, y left, z up. A camera rides a continuous pan joint atop a short mast; a planar
     lidar sits at the front of the top plate. -->
<robot name="husky">
  <material name="yellow"><color rgba="0.95 0.75 0.05 1"/></material>
  <material name="black"><color rgba="0.08 0.08 0.08 1"/></material>
  <material name="grey"><color rgba="0.35 0.35 0.38 1"/></material>

  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.06"/>
      <mass value="40.0"/>
      <!-- solid box 0.99 x 0.44 x 0.25 m -->
      <inertia ixx="0.8537" ixy="0" ixz="0" iyy="3.4755" iyz="0" izz="3.9122"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.06"/>
      <geometry><box size="0.99 0.44 0.25"/></geometry>
      <material name="yellow"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.06"/>
      <geometry><box size="0.99 0.44 0.25"/></geometry>
    </collision>
  </link>

  <link name="front_left_wheel">
    <inertial><mass value="2.5"/><inertia ixx="0.0197" ixy="0" ixz="0" iyy="0.0340" iyz="0" izz="0.0197"/></inertial>
    <visual><origin rpy="1.5707963 0 0"/><geometry><cylinder radius="0.165" length="0.114"/></geometry><material name="black"/></visual>
    <collision><origin rpy="1.5707963 0 0"/><geometry><cylinder radius="0.165" length="0.114"/></geometry></collision>
  </link>
  <joint name="front_left_wheel_joint" type="continuous">
    <parent link="base_link"/><child link="front_left_wheel"/>
    <origin xyz="0.256 0.2775 0"/><axis xyz="0 1 0"/>
    <limit effort="60" velocity="9.0"/>
  </joint>

  <link name="front_right_wheel">
    <inertial><mass value="2.5"/><inertia ixx="0.0197" ixy="0" ixz="0" iyy="0.0340" iyz="0" izz="0.0197"/></inertial>
    <visual><origin rpy="1.5707963 0 0"/><geometry><cylinder radius="0.165" length="0.114"/></geometry><material name="black"/></visual>
    <collision><origin rpy="1.5707963 0 0"/><geometry><cylinder radius="0.165" length="0.114"/></geometry></collision>
  </link>
  <joint name="front_right_wheel_joint" type="continuous">
    <parent link="base_link"/><child link="front_right_wheel"/>
    <origin xyz="0.256 -0.2775 0"/><axis xyz="0 1 0"/>
    <limit effort="60" velocity="9.0"/>
  </joint>

  <link name="rear_left_wheel">
    <inertial><mass value="2.5"/><inertia ixx="0.0197" ixy="0" ixz="0" iyy="0.0340" iyz="0" izz="0.0197"/></inertial>
    <visual><origin rpy="1.5707963 0 0"/><geometry><cylinder radius="0.165" length="0.114"/></geometry><material name="black"/></visual>
    <collision><origin rpy="1.5707963 0 0"/><geometry><cylinder radius="0.165" length="0.114"/></geometry></collision>
  </link>
  <joint name="rear_left_wheel_joint" type="continuous">
    <parent link="base_link"/><child link="rear_left_wheel"/>
    <origin xyz="-0.256 0.2775 0"/><axis xyz="0 1 0"/>
    <limit effort="60" velocity="9.0"/>
  </joint>

  <link name="rear_right_wheel">
    <inertial><mass value="2.5"/><inertia ixx="0.0197" ixy="0" ixz="0" iyy="0.0340" iyz="0" izz="0.0197"/></inertial>
    <visual><origin rpy="1.5707963 0 0"/><geometry><cylinder radius="0.165" length="0.114"/></geometry><material name="black"/></visual>
    <collision><origin rpy="1.5707963 0 0"/><geometry><cylinder radius="0.165" length="0.114"/></geometry></collision>
  </link>
  <joint name="rear_right_wheel_joint" type="continuous">
    <parent link="base_link"/><child link="rear_right_wheel"/>
    <origin xyz="-0.256 -0.2775 0"/><axis xyz="0 1 0"/>
    <limit effort="60" velocity="9.0"/>
  </joint>

  <!-- Short mast at the rear half of the top plate, carrying the pan head. -->
  <link name="mast_link">
    <inertial><origin xyz="0 0 0.15"/><mass value="0.5"/><inertia ixx="0.0038" ixy="0" ixz="0" iyy="0.0038" iyz="0" izz="0.0001"/></inertial>
    <visual><origin xyz="0 0 0.15"/><geometry><cylinder radius="0.02" length="0.30"/></geometry><material name="grey"/></visual>
  </link>
  <joint name="mast_joint" type="fixed">
    <parent link="base_link"/><child link="mast_link"/>
    <origin xyz="-0.20 0 0.185"/>
  </joint>

  <link name="camera_pan_link">
    <inertial><mass value="0.2"/><inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.0002"/></inertial>
    <visual><origin xyz="0 0 0.03"/><geometry><box size="0.06 0.10 0.06"/></geometry><material name="black"/></visual>
  </link>
  <joint name="camera_pan_joint" type="continuous">
    <parent link="mast_link"/><child link="camera_pan_link"/>
    <origin xyz="0 0 0.30"/><axis xyz="0 0 1"/>
    <limit effort="5" velocity="6.0"/>
  </joint>

  <!-- Optical centre 5 cm ahead of the pan axis (offset from every link origin), pitched
       15 degrees down so that the goal stays in view from 30 m out to capture range. -->
  <link name="camera_link">
    <inertial><mass value="0.05"/><inertia ixx="0.00001" ixy="0" ixz="0" iyy="0.00001" iyz="0" izz="0.00001"/></inertial>
  </link>
  <joint name="camera_joint" type="fixed">
    <parent link="camera_pan_link"/><child link="camera_link"/>
    <origin xyz="0.05 0 0.03" rpy="0 0.2617994 0"/>
  </joint>

  <link name="lidar_link">
    <inertial><mass value="0.3"/><inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.0003"/></inertial>
    <visual><origin xyz="0 0 0.03"/><geometry><cylinder radius="0.04" length="0.06"/></geometry><material name="black"/></visual>
  </link>
  <joint name="lidar_joint" type="fixed">
    <parent link="base_link"/><child link="lidar_link"/>
    <origin xyz="0.40 0 0.185"/>
  </joint>
</robot>

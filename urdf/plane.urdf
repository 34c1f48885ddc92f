<?xml version="1.0"?>
<!-- Flat ground: an infinite plane z = 0 for contacts (one clean contact normal for the
     wheels), drawn as a 400 x 400 m slab whose top face is z = 0. -->
<robot name="ground">
  <link name="ground_link">
    <inertial><mass value="0"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>
    <visual><origin xyz="0 0 -0.05"/><geometry><box size="400 400 0.1"/></geometry><material name="ground"><color rgba="0.55 0.57 0.52 1"/></material></visual>
    <collision><geometry><plane normal="0 0 1"/></geometry></collision>
  </link>
</robot>

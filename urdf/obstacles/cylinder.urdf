<?xml version="1.0"?>
<!-- A static cylindrical obstacle (pillar), radius 0.5 m, height 1.0 m, origin at its centre.
     pbtrack rewrites radius and length to the scenario's sizes before loading. -->
<robot name="cylinder_obstacle">
  <link name="obstacle_link">
    <inertial><mass value="0"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>
    <visual><geometry><cylinder radius="0.5" length="1.0"/></geometry><material name="grey"><color rgba="0.45 0.45 0.50 1"/></material></visual>
    <collision><geometry><cylinder radius="0.5" length="1.0"/></geometry></collision>
  </link>
</robot>

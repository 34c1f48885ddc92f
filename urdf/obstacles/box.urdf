<?xml version="1.0"?>
<!-- A static box obstacle, 1 x 1 x 1 m, origin at its centre.
     pbtrack rewrites the size to the scenario's before loading. -->
<robot name="box_obstacle">
  <link name="obstacle_link">
    <inertial><mass value="0"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>
    <visual><geometry><box size="1 1 1"/></geometry><material name="grey"><color rgba="0.50 0.42 0.38 1"/></material></visual>
    <collision><geometry><box size="1 1 1"/></geometry></collision>
  </link>
</robot>

<?xml version="1.0"?>
<!-- The goal: a saturated-colour ball of radius 0.25 m. Its colour is set at load time from the
     scenario (goal.color). Massless: the scenario's motion moves it. -->
<robot name="goal_ball">
  <link name="goal_link">
    <inertial><mass value="0"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>
    <visual><geometry><sphere radius="0.25"/></geometry><material name="red"><color rgba="1 0 0 1"/></material></visual>
    <collision><geometry><sphere radius="0.25"/></geometry></collision>
  </link>
</robot>

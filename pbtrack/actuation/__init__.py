"""Actuation: turning a (v, ω) command into motion of the robot's base.

Two bases share one interface (:class:`pbtrack.actuation.base.Base`): the ideal unicycle
(``kinematic``) and the skid-steer base driven through its wheel motors (``dynamic``).
"""

"""Sensors: what the robot measures of the world."""

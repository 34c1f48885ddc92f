"""Perception: the line of sight to the goal as the guidance sees it."""

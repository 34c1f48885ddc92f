"""Guidance: the proportional navigation law, its closed forms, and the mode machine.

Pure: nothing here imports PyBullet.
"""

"""The tracker: perception, the obstacle model and the mode arbiter."""

"""The run loop: world, perception, guidance and actuation tick by tick."""

"""The environment: world, robot base, goal motion, sensors; observations in, commands out."""

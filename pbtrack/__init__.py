"""pbtrack: a vision-in-the-loop PyBullet tracker using proportional navigation."""

__version__ = "0.1.0"

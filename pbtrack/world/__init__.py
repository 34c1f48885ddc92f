"""The PyBullet world: one DIRECT client, its bodies, and queries on them."""

from pbtrack.world.world import World

__all__ = ["World"]

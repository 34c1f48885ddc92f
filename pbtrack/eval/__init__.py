"""Evaluation at scale: suites of episodes (a base scenario × factors × seeds), run on a
local process pool or a Ray cluster, logged one JSON line per episode, and summarised."""

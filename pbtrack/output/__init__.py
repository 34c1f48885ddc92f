"""Writing a run's outputs: files written atomically, and the plots."""

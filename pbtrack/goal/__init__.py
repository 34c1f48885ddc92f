"""The goal: how it moves."""

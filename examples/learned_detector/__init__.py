"""A detector learned from `pbtrack dataset` output (see README.md)."""

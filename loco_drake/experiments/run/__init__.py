"""Whole-body BID running of the humanoid (thesis §6.8.2), optionally between two walks."""

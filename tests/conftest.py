"""Shared test configuration."""

import os
import sys

# Shared test helpers (e.g. ``headless``) live beside this file.
sys.path.insert(0, os.path.dirname(__file__))

os.environ.setdefault("MPLBACKEND", "Agg")

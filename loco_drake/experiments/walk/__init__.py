"""Whole-body DCM walking of the humanoid (thesis ch. 5 embedded in the ch. 4 QP)."""

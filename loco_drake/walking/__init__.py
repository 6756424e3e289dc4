"""Pure-numpy DCM walking core (thesis chapter 5)."""

"""Whole-body QP controller core (thesis chapter 4) on Drake's MathematicalProgram."""

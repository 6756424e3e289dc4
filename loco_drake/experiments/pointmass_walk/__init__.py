"""Point-mass DCM walking on point feet (thesis §5.4.1, Figs. 5.9–5.11)."""

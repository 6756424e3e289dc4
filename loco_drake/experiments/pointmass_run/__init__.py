"""BID running of a point mass on point feet (thesis §6.8.1), with the down-force search."""

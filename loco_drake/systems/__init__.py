"""Drake LeafSystems: thin shells around the pure cores."""

"""Walk → run → walk: DCM walking, BID running and DCM walking in one diagram."""

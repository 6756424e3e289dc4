"""Pure-numpy BID running core (thesis chapter 6)."""

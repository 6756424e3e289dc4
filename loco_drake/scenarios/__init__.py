"""Diagram builders and named scenarios."""

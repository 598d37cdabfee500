"""Elevator-specific runs: the thesis' load cases and the thesis check."""

"""Rides as signals: recordings (measured and synthetic), signal primitives, ISO weighting,
ride analysis, figures.
"""

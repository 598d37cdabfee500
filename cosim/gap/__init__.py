"""The gap between a simulated and a measured ride: the metric, the reproduction of a recorded
ride, shaft-locked features, the report.
"""

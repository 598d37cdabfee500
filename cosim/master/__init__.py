"""The co-simulation master: the plan (graph), port matching, the execution over FMI slaves,
the algorithm (base step, decimation), observers (recording), results, isolation.
"""

"""The system spec: YAML sources with lines, expressions, units, the spec model (extends,
overrides, validation).
"""

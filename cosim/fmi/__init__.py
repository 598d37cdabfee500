"""FMUs as files: their model description, building them from pythonfmu sources, C FMUs,
extraction.
"""

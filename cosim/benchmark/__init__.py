"""The gap benchmark: the diagnosis scored on recordings of a truth model whose effects are
withheld.
"""

"""The diagnosis: which unmodelled effect of the catalogue opens a gap, fitted and checked held
out.
"""

"""The `cosim` command line."""

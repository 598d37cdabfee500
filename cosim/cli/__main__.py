"""`python -m cosim.cli`."""

from cosim.cli.main import run_and_exit

run_and_exit()

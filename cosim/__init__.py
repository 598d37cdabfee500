"""Elevator co-simulation toolkit: FMI 2.0 co-simulation master, FMU build and ride analysis.

The small functional API: `load_spec`, `build_plan`, `simulate`, `read_results`.
"""

__version__ = "0.1.0"

from cosim.errors import SpecError
from cosim.master.plan import CheckError, build_plan  # noqa: E402
from cosim.master.results import read_results  # noqa: E402
from cosim.master.run import simulate  # noqa: E402
from cosim.spec.load import load_spec  # noqa: E402

__all__ = ["CheckError", "SpecError", "build_plan", "load_spec", "read_results", "simulate"]

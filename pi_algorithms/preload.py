"""Import, once, what the PI programs use (Pinocchio, pandas' CSV parser, scipy, YAML, every PI
program): the local runner's warm processes import this, then fork one child per program.

Everything else in ``pi_algorithms`` imports these libraries where it uses them, so that
``pibench --help`` and ``pibench list-pis`` stay fast.
"""

import pandas.io.parsers  # noqa: F401
import pinocchio  # noqa: F401
import scipy.ndimage  # noqa: F401
import scipy.spatial  # noqa: F401
import scipy.spatial.transform  # noqa: F401
import tqdm  # noqa: F401
import yaml  # noqa: F401

from pi_algorithms.errors import InputError
from pi_algorithms.programs import load_result
from pi_algorithms.registry import classify_inputs, list_programs

PROGRAMS = list_programs()


def prepare(inputs: list[str]) -> None:
    """What the PI programs of one run share, computed once before they fork (the local runner's
    run process, the docker runner's container): the run's PI-core result in the physical mode
    (``programs.load_result``, robot model included), which every program but
    ``balance_reference`` starts from. An input error is left for each program to report.
    """
    try:
        load_result(classify_inputs(inputs))
    except InputError:
        pass

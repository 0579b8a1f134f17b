"""pibench PI core: read runs in the unified EUROBENCH format, compute Performance Indicators.

Layout (data flows top to bottom):

- ``ingest``     : read and validate a run folder and robot.yaml (clear errors with file/row/column)
- ``model``      : the Pinocchio robot model (free-flyer base, feet, soles, limits)
- ``dynamics``   : the one Pinocchio pass per frame that feeds every metric
- ``metrics``    : pure functions over arrays (ZMP, CoP, capture point, FPE, BoS distances, ...)
- ``aggregates`` : per-run and per-phase reductions of per-frame metrics
- ``outputs``    : EUROBENCH PI YAML files and the per-frame metrics table
- ``pipeline``   : wires the above into ``compute_run``
- ``registry``   : the PI programs (name, inputs, outputs) behind ``run_pi`` and
  ``pibench list-pis``
"""

__version__ = "0.1.0"

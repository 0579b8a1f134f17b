"""Benchmark protocols: YAML definitions, experiment runner, inter-run aggregation and score.

- ``load_protocol(id_or_path) -> Protocol`` and ``list_protocols()`` read ``protocols/*.yaml``
  (``$PIBENCH_PROTOCOLS_DIR`` overrides the folder); schema in docs/protocols.md.
- ``summarize_experiment(protocol, runs) -> dict``: per-condition aggregates and the score.
"""

from pi_algorithms.protocol.schema import (
    ControlledVariable,
    PIAlgo,
    PISpec,
    Protocol,
    Scoring,
    list_protocols,
    load_protocol,
    protocols_dir,
)
from pi_algorithms.protocol.summary import summarize_experiment

__all__ = [
    "ControlledVariable",
    "PIAlgo",
    "PISpec",
    "Protocol",
    "Scoring",
    "list_protocols",
    "load_protocol",
    "protocols_dir",
    "summarize_experiment",
]

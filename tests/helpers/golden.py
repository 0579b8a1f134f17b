"""Golden PI outputs of the shipped real trials: what the PI programs write for each REEM-C
sit-to-stand trial of ``sample_data/reemc_sts``, kept in ``tests/data/golden/<trial>.yaml``
(``{program: {pi_name: EUROBENCH document}}``) and compared by
``tests/pi_core/test_golden_outputs.py``.

Regenerate (``python tests/helpers/golden.py``) only when a change of the PI values is intended
(a fixed bug, a new PI, a changed definition), and say in the commit which PIs moved and why; a
golden test that fails after a refactoring means the refactoring changed results.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import numpy as np
import yaml

if __package__ in (None, ""):  # run as a script: tests/ on the path
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from helpers.data import REPO, STS_EXPERIMENT, STS_TRIALS  # noqa: E402

GOLDEN = REPO / "tests" / "data" / "golden"
#: the PI programs whose outputs are kept: the balance PIs (``pibench compute``), the sit-to-stand
#: events and the contact wrench cone margin
PROGRAMS = ("balance", "sit_to_stand", "wrench_cone_margin")
#: relative / absolute tolerance of numbers (round-off of other BLAS builds, not behaviour)
RTOL, ATOL = 1e-7, 1e-9


def compute_outputs(trial: str) -> dict[str, dict[str, dict]]:
    """Run ``PROGRAMS`` on the trial (its files plus the robot's) as ``run_pi`` does; the
    ``<pi>.yaml`` documents each wrote, by program and PI name.
    """
    from pi_algorithms.registry import check_inputs, classify_inputs, get_program

    files = [*sorted((STS_EXPERIMENT / trial).iterdir()), STS_EXPERIMENT / "robot.yaml",
             STS_EXPERIMENT / "reemc_identified.urdf"]
    inputs = classify_inputs([p for p in files if p.suffix in (".csv", ".yaml", ".urdf")])
    outputs = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name in PROGRAMS:
            program = get_program(name)
            check_inputs(program, inputs)
            out = Path(tmp) / name
            program.run(inputs, out)
            outputs[name] = {p.stem: yaml.safe_load(p.read_text())
                             for p in sorted(out.glob("*.yaml"))}
    return outputs


def differences(expected: dict, actual: dict, where: str = "") -> list[str]:
    """Where two documents (or mappings of them) differ: keys, types, units, labels and strings
    exactly, numbers within ``RTOL``/``ATOL`` (NaN equal to NaN).
    """
    if isinstance(expected, dict) and isinstance(actual, dict):
        found = [f"{where}/{k}: missing" for k in expected.keys() - actual.keys()]
        found += [f"{where}/{k}: not in the golden file" for k in actual.keys() - expected.keys()]
        for key in expected.keys() & actual.keys():
            found += differences(expected[key], actual[key], f"{where}/{key}")
        return found
    numeric = (int, float, list)
    if isinstance(expected, numeric) and isinstance(actual, numeric) and not isinstance(
            expected, bool):
        try:
            e, a = np.asarray(expected, dtype=float), np.asarray(actual, dtype=float)
        except ValueError:  # lists of labels
            return [] if expected == actual else [f"{where}: {actual!r} != {expected!r}"]
        if e.shape != a.shape or not np.allclose(a, e, rtol=RTOL, atol=ATOL, equal_nan=True):
            return [f"{where}: {actual!r} != {expected!r}"]
        return []
    return [] if expected == actual else [f"{where}: {actual!r} != {expected!r}"]


def main() -> int:
    """Write ``tests/data/golden/<trial>.yaml`` for every shipped trial."""
    GOLDEN.mkdir(parents=True, exist_ok=True)
    for trial in STS_TRIALS:
        path = GOLDEN / f"{trial}.yaml"
        header = (f"# Golden PI outputs of sample_data/reemc_sts/{trial} (tests/helpers/golden.py)."
                  "\n# Regenerate only for an intended change of PI values: "
                  "python tests/helpers/golden.py\n")
        body = yaml.safe_dump(compute_outputs(trial), sort_keys=True, allow_unicode=True)
        path.write_text(header + body)
        print(f"wrote {path.relative_to(REPO)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

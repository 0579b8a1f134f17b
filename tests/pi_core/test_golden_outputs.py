"""The PI programs reproduce the golden outputs of the shipped real trials (tests/data/golden,
made by tests/helpers/golden.py): a refactoring must not move any PI value.
"""

from __future__ import annotations

import pytest
import yaml
from helpers.data import STS_TRIALS
from helpers.golden import GOLDEN, compute_outputs, differences


@pytest.mark.parametrize("trial", STS_TRIALS)
def test_programs_write_the_golden_pis(trial):
    expected = yaml.safe_load((GOLDEN / f"{trial}.yaml").read_text())
    found = differences(expected, compute_outputs(trial))
    assert not found, "\n".join(found[:20]) + "\n(intended? python tests/helpers/golden.py)"


def test_a_moved_value_is_reported():
    """The comparison fails on a changed number, a changed string and a missing PI."""
    doc = {"p": {"a": {"type": "scalar", "value": 1.0, "unit": "m"}, "b": {"type": "string",
                                                                          "value": "x"}}}
    assert differences(doc, doc) == []
    moved = {"p": {"a": {"type": "scalar", "value": 1.0 + 1e-5, "unit": "m"},
                   "b": {"type": "string", "value": "y"}}}
    assert len(differences(doc, moved)) == 2
    assert differences(doc, {"p": {"a": doc["p"]["a"]}}) == ["/p/b: missing"]
    nan = {"v": {"type": "vector", "value": [float("nan"), 2.0]}}
    assert differences(nan, nan) == []

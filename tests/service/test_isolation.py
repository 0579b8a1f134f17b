"""Parse worker processes (app.services.isolation): the time and memory budgets of a check, and
errors carried back with their detail. Real spawned processes, real limits.
"""

from __future__ import annotations

import time

import pytest

from app.core.config import MiB, Settings
from app.core.errors import Invalid
from app.services.isolation import run_isolated
from app.services.urdf import check_urdf


def test_an_overrun_is_422_and_the_next_call_gets_a_fresh_worker(tmp_path):
    settings = Settings(data_dir=tmp_path, parse_timeout=3.0)
    start = time.monotonic()
    with pytest.raises(Invalid, match="checking the upload took longer than 3 s") as err:
        run_isolated(settings, "the upload", time.sleep, 60)
    assert time.monotonic() - start < 30 and err.value.detail == {"limit_seconds": 3.0}
    assert run_isolated(settings, "the upload", sum, [1, 2, 3]) == 6


def test_memory_beyond_the_budget_is_422(tmp_path):
    settings = Settings(data_dir=tmp_path, parse_memory_bytes=1024 * MiB)
    with pytest.raises(Invalid, match="needs more than 1024 MiB of memory"):
        run_isolated(settings, "the robot", bytearray, 2048 * MiB)
    assert len(run_isolated(settings, "the robot", bytearray, 8 * MiB)) == 8 * MiB


def test_a_check_error_comes_back_with_its_detail(tmp_path):
    settings = Settings(data_dir=tmp_path)
    with pytest.raises(Invalid) as err:
        run_isolated(
            settings, "the robot", check_urdf, b"<robot name='x'>\n<link name=", "r.urdf", [], 10
        )
    assert err.value.status_code == 422 and "malformed XML" in err.value.message
    assert err.value.detail["file"] == "r.urdf" and err.value.detail["row"] == 2

"""Shared handling of input errors for the PI sub-commands: message on stderr, exit code 2."""

from __future__ import annotations

import sys
from collections.abc import Callable

from pi_algorithms.errors import InputError

INPUT_ERROR_EXIT = 2


def report_input_errors(work: Callable[[], int]) -> int:
    """Run ``work``; an ``InputError`` is printed as ``error: <where>: <what>`` and gives exit 2."""
    try:
        return work()
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return INPUT_ERROR_EXIT

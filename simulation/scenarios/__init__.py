"""Scenarios behind ``pibench generate``: each module exposes ``add_arguments(parser)`` and
``run(args) -> int`` and writes an experiment folder (robot files + one folder per run).
"""

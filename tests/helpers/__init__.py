"""Helpers shared by the tests (and the benchmarks): the bundled data's paths, the service's test
settings and clients, hostile inputs, local Celery workers and a served app for the browser tests.
Fixtures live in ``tests/conftest.py``; modules here hold plain functions and constants.
"""

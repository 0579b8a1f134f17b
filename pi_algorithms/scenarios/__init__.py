"""Scenario PIs: sit-to-stand, push recovery, heavy interaction."""

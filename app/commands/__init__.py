"""``pibench serve`` and ``pibench worker`` (see pi_algorithms.cli for the module contract)."""

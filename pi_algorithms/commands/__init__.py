"""Sub-commands of the ``pibench`` CLI (see ``pi_algorithms.cli``)."""

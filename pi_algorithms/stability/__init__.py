"""Stability margins: contact wrench cone (``wrench_cone``) and Lyapunov energy margin (``lyapunov``)."""

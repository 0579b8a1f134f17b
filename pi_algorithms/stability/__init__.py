"""Stability margins: contact wrench cone (``wrench_cone``, its contacts ``contacts`` and a carried
payload's load ``payload``) and Lyapunov energy margin (``lyapunov``).
"""

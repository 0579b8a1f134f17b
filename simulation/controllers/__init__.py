"""Controllers, one module per paper: ``joint_pd`` (position control with gravity compensation),
``hyon`` (Hyon, Hale, Cheng 2007), ``abi_farraj`` (Abi-Farraj et al. 2019), ``series_elastic``
(Spyrakos-Papastavridis et al.). Each computes joint torques (N m, ``Scene.joint_names`` order)
from the state of a :class:`simulation.scene.Scene`.
"""

"""MuJoCo reference-data generator: scenes built from the robot files, controllers from the papers,
scenarios that write runs in the unified format with the simulator's contact forces as ground truth.

- ``simulation.scene``: :class:`~simulation.scene.Scene` (MuJoCo model + Pinocchio maps + contacts).
- ``simulation.dataset_writer``: :class:`~simulation.dataset_writer.RunRecorder`, ``write_run``.
- ``simulation.controllers``: one module per controller (joint PD, Hyon 2007, Abi-Farraj 2019, SEA).
- ``simulation.scenarios``: ``sit_to_stand``, ``push_recovery``, ``heavy_interaction``.
- ``simulation.command``: ``pibench generate SCENARIO ...``.
"""

"""Read and validate robot.yaml and run folders of the unified format (errors name
file/row/column/key).
"""

from pi_algorithms.ingest.robot_config import RobotConfig, load_robot_config
from pi_algorithms.ingest.run import RunData, find_run_files, read_run, read_run_files

__all__ = [
    "RobotConfig",
    "load_robot_config",
    "RunData",
    "find_run_files",
    "read_run",
    "read_run_files",
]

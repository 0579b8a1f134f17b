"""The input roles of a run: what each file of a EUROBENCH run folder (or of a ``run_pi`` call)
is, and how its name is recognised (``registry.classify_inputs``).
"""

from __future__ import annotations

from enum import Enum


class InputRole(str, Enum):
    """One input file's role; the member is its string (``InputRole.POS == "pos"``)."""

    POS = "pos"  # joint and base positions per frame (pos.csv)
    VEL = "vel"
    ACC = "acc"
    TRQ = "trq"  # joint torques, N m
    FTL = "ftl"  # left foot F/T sensor wrench, sensor frame
    FTR = "ftr"
    EXT_WRENCH = "ext_wrench"  # measured external wrenches (pushes, hand contacts, payloads)
    CHAIR = "chair"  # chair force plate, chair*.csv
    REFERENCE = "reference"  # reference joint trajectory, reference*.csv
    CONDITION = "condition"  # condition.yaml
    ROBOT = "robot"  # robot.yaml
    URDF = "urdf"

    def __str__(self) -> str:
        return self.value

    def __format__(self, spec: str) -> str:
        return format(self.value, spec)


#: the per-frame CSV files every run has, read on the pos.csv clock
KINEMATIC_ROLES = (InputRole.POS, InputRole.VEL, InputRole.ACC)
#: per-frame CSV files a run may have, named ``<role>.csv`` (or ``*_<role>.csv``)
OPTIONAL_FRAME_ROLES = (InputRole.TRQ, InputRole.FTL, InputRole.FTR, InputRole.EXT_WRENCH)
#: CSV files recognised by their name's start (``chair_z_pre.csv``), on a clock of their own
PREFIX_ROLES = (InputRole.CHAIR, InputRole.REFERENCE)
#: the files of a run folder (not the robot's)
RUN_ROLES = (*KINEMATIC_ROLES, *OPTIONAL_FRAME_ROLES, *PREFIX_ROLES, InputRole.CONDITION)

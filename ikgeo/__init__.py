"""ikgeo: the intrinsic geometry of diffusion models under constrained inverse kinematics.

Public names: :func:`load_robot` (UR5 / Panda kinematics and analytic IK),
:data:`FAMILIES` and :class:`Constraint` (the seven task-space constraint families).
"""

from ikgeo.constraints import FAMILIES, FAMILY_NAMES, Constraint, Family, encode_conditions, get_family
from ikgeo.robots import ROBOTS, Robot, load_robot

__all__ = ["ROBOTS", "Robot", "load_robot", "FAMILIES", "FAMILY_NAMES", "Family", "Constraint",
           "encode_conditions", "get_family"]
__version__ = "0.1.0"

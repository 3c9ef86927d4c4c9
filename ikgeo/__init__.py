"""ikgeo: the intrinsic geometry of diffusion models under constrained inverse kinematics.

Public names: :func:`load_robot` (UR5 / Panda kinematics and analytic IK; further arms
with :func:`register_robot` and :class:`RobotSpec`, or from the modules named in
``IKGEO_PLUGINS``),
:data:`FAMILIES` and :class:`Constraint` (the seven task-space constraint families),
:mod:`ikgeo.data` (``ikgeo.data.build``), :func:`build_denoiser` and :func:`load_model`
(the diffusion model), :data:`PRESETS`.
"""

from ikgeo.constraints import FAMILIES, FAMILY_NAMES, Constraint, Family, encode_conditions, get_family
from ikgeo.robots import ROBOTS, Robot, RobotSpec, load_plugins, load_robot, register_robot
from ikgeo.presets import PRESETS, get_preset
from ikgeo import data
from ikgeo.diffusion import build_denoiser, load_model

__all__ = ["ROBOTS", "Robot", "RobotSpec", "load_robot", "register_robot", "FAMILIES", "FAMILY_NAMES", "Family", "Constraint",
           "encode_conditions", "get_family", "PRESETS", "get_preset", "data", "build_denoiser", "load_model"]
__version__ = "0.1.0"

load_plugins()

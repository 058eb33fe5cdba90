"""The pymunk drift world: ocean currents, a robot, static plans against learned policies.

``world`` (the pymunk space), ``robot``, ``currents``, ``discretise`` (a current as
the grid's drift), ``controllers``, ``lineup`` (the standard controllers),
``simulate`` (one episode), ``evaluate`` (many seeds), ``figures``, ``animate`` and
``cli``.
pymunk is imported only when a space is built.
"""

from .controllers import ConstantThrust, LearnedPolicy, PlanFollower, ReplanningAStar
from .currents import CURRENTS, Current, make_current
from .robot import Robot
from .simulate import METRICS, Episode, simulate

__all__ = [
    "CURRENTS",
    "ConstantThrust",
    "METRICS",
    "Current",
    "Episode",
    "LearnedPolicy",
    "PlanFollower",
    "ReplanningAStar",
    "Robot",
    "make_current",
    "simulate",
]

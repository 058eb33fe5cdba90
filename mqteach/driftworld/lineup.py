"""The standard controllers of the comparison, built for one current and strength.

* ``"A*"``: a :class:`PlanFollower` of ``mqteach.baselines.astar.astar`` (drift-free grid plan).
* ``"OMPL"``: a :class:`PlanFollower` of ``mqteach.baselines.ompl_planners.plan_ompl``
  (RRT*, path length, a fixed seed and iteration count: a reproducible plan).
* ``"replanning A*"``: :class:`ReplanningAStar`, replanning every 2 s.
* a learned policy per strategy (``"softmax"``, ``"epsilon-greedy"``, ...): the
  greedy policy of ``mqteach.learner.train`` on the grid MDP whose drift matches the
  current (:func:`~mqteach.driftworld.discretise.discretise`).
* ``"optimal"``: the DP-optimal policy of that same grid MDP, the upper reference
  for any learned policy on it.

Static plans do not depend on the current and are made once; the learned and
optimal policies are made per strength (the MDP they solve changes with it).
"""

from __future__ import annotations

from .._checks import _show, check_weights
from ..config import DEFAULT_EPISODES, DEFAULT_WEIGHTS
from .controllers import LearnedPolicy, PlanFollower, ReplanningAStar
from .currents import make_current
from .discretise import discretise
from .robot import Robot

STATIC = ("A*", "OMPL", "replanning A*")
LEARNED = ("softmax", "epsilon-greedy", "adaptive-epsilon")
DEFAULT_LINEUP = ("A*", "OMPL", "replanning A*", "softmax")


class Lineup:
    """``Lineup(world, current, ...)(strength)`` -> dict label -> controller.

    Args:
        world: the ContinuousWorld.
        current: the current's name; the learned policies are trained for it.
        include: labels among :data:`STATIC`, :data:`LEARNED` and ``"optimal"``.
        weights: (path, safety) weights for every planner and policy.
        episodes: training episodes of each learned policy; ``seed`` their seed
            (and OMPL's).
        robot: the Robot (its top speed sets the grid drift's probability).
        replan_every: s, the replanning period.
        ompl_planner, ompl_iterations: the OMPL planner and its iteration budget
            (None: the planner's default budget).
    """

    def __init__(
        self,
        world,
        current: str = "double-gyre",
        include=DEFAULT_LINEUP,
        weights=DEFAULT_WEIGHTS,
        episodes: int = DEFAULT_EPISODES,
        seed: int = 0,
        robot: Robot | None = None,
        replan_every: float = 2.0,
        ompl_planner: str = "RRTstar",
        ompl_iterations: int | None = None,
    ):
        allowed = (*STATIC, *LEARNED, "optimal")
        include = tuple(include)
        bad = [c for c in include if c not in allowed]
        if bad or not include:
            raise ValueError(
                f"include must list controllers among {list(allowed)}, got {_show(include)}"
            )
        make_current(current, world, 0.0)  # validate the name now
        self.world, self.current, self.include = world, current, include
        self.weights = tuple(check_weights(weights, 2))
        self.episodes, self.seed = episodes, seed
        self.robot = Robot() if robot is None else robot
        self.replan_every = replan_every
        self.ompl_planner, self.ompl_iterations = ompl_planner, ompl_iterations
        self.plans: dict = {}
        self.grids: dict = {}
        self.trained: dict = {}
        self._static: dict = {}

    def _static_controllers(self) -> dict:
        if self._static:
            return self._static
        world = self.world
        if "A*" in self.include or "replanning A*" in self.include:
            from ..baselines.astar import astar

            self.plans["A*"] = astar(world.grid, weights=self.weights, cell_size=world.cell_size)
        if "A*" in self.include:
            self._static["A*"] = PlanFollower(self.plans["A*"], label="A*")
        if "OMPL" in self.include:
            from ..baselines.ompl_planners import plan_ompl

            plan = plan_ompl(
                world,
                planner=self.ompl_planner,
                objective="length",
                seed=self.seed,
                iterations=self.ompl_iterations,
                robot_radius=self.robot.radius,
            )
            self.plans["OMPL"] = plan
            self._static["OMPL"] = PlanFollower(plan, label="OMPL")
        if "replanning A*" in self.include:
            self._static["replanning A*"] = ReplanningAStar(
                world, weights=self.weights, every=self.replan_every, label="replanning A*"
            )
        return self._static

    def grid_for(self, strength: float):
        """The grid MDP matching the current at ``strength`` (cached)."""
        if strength not in self.grids:
            water = make_current(self.current, self.world, strength, seed=self.seed)
            self.grids[strength] = discretise(water, self.robot)
        return self.grids[strength]

    def policies(self, strength: float) -> dict:
        """label -> LearnedPolicy for the learned and optimal entries at ``strength``."""
        out = {}
        wanted = [c for c in self.include if c in LEARNED or c == "optimal"]
        if not wanted:
            return out
        grid = self.grid_for(strength)
        for label in wanted:
            key = (label, strength)
            if key not in self.trained:
                if label == "optimal":
                    from ..dp import value_iteration

                    self.trained[key] = value_iteration(grid.to_mdp(), self.weights)
                else:
                    from ..learner import train

                    self.trained[key] = train(
                        grid,
                        weights=self.weights,
                        strategy=label,
                        episodes=self.episodes,
                        seed=self.seed,
                    )
            out[label] = LearnedPolicy(
                self.trained[key].Q, self.weights, world=self.world, label=label
            )
        return out

    def __call__(self, strength: float) -> dict:
        static = self._static_controllers()
        learned = self.policies(float(strength))
        return {label: static.get(label) or learned[label] for label in self.include}

"""The standard controllers of the comparison, built for one current and strength.

* ``"A*"``: a :class:`PlanFollower` of ``mqteach.baselines.astar.astar`` (drift-free grid plan).
* ``"OMPL"``: a :class:`PlanFollower` of ``mqteach.baselines.ompl_planners.plan_ompl``
  (RRT*, path length, a fixed seed and iteration count: a reproducible plan).
* ``"replanning A*"``: :class:`ReplanningAStar`, replanning every 2 s.
* a learned policy per strategy (``"softmax"``, ``"epsilon-greedy"``, ...): the
  greedy policy of ``mqteach.learn.learner.train`` on the grid MDP whose drift matches the
  current (:func:`~mqteach.driftworld.discretise.discretise`). With
  ``training_seeds`` one policy per strategy and training seed, labelled
  ``"softmax (seed 3)"``: one Q-table is one draw, and a comparison of strategies
  needs several (:func:`strategy_of` gives the strategy back from a label).
* ``"optimal"``: the DP-optimal policy of that same grid MDP, the upper reference
  for any learned policy on it.

Static plans do not depend on the current and are made once; the learned and
optimal policies are made per strength (the MDP they solve changes with it).

OMPL has wheels for some platforms only (Linux x86-64, macOS arm64).
:func:`unavailable` says why a controller cannot be built here, and
``Lineup(..., skip_unavailable=True)`` leaves such controllers out (their reasons
in ``Lineup.left_out``) so that a comparison runs everywhere with the rest.
"""

from __future__ import annotations

from importlib import import_module

from ..learn.config import DEFAULT_EPISODES, DEFAULT_WEIGHTS
from ..validation import (
    _show,
    check_flag,
    check_jobs,
    check_positive_int,
    check_real,
    check_seed,
    check_weights,
)
from .controllers import LearnedPolicy, PlanFollower, ReplanningAStar
from .currents import check_strengths, make_current
from .discretise import discretise
from .robot import Robot

STATIC = ("A*", "OMPL", "replanning A*")
LEARNED = ("softmax", "epsilon-greedy", "adaptive-epsilon")
# Learned in the continuous kinematic model over tile-coded positions (notebook 07).
APPROXIMATE = ("linear-q",)
DEFAULT_LINEUP = ("A*", "OMPL", "replanning A*", "softmax")
# The module each optional controller needs (importing it loads its dependency).
NEEDS = {"OMPL": "mqteach.baselines.ompl_planners"}


def unavailable(label: str) -> str | None:
    """Why the controller ``label`` cannot be built here (one line), or None if it can.

    Only ``"OMPL"`` can be unavailable: it needs the ``ompl`` wheel, which exists for
    Linux x86-64 and macOS arm64 only (or fails to load)."""
    module = NEEDS.get(label)
    if module is None:
        return None
    try:
        import_module(module)
    except ImportError as exc:
        cause = exc.__cause__ if exc.__cause__ is not None else exc
        return (
            f"the 'ompl' package cannot be imported here ({cause}); it has wheels for "
            "Linux x86-64 and macOS arm64 only"
        )
    return None


class Lineup:
    """``Lineup(world, current, ...)(strength)`` -> dict label -> controller.

    Args:
        world: the ContinuousWorld.
        current: the current's name; the learned policies are trained for it.
        include: labels among :data:`STATIC`, :data:`LEARNED`, :data:`APPROXIMATE` and
            ``"optimal"``.
        weights: (path, safety) weights for every planner and policy.
        episodes: training episodes of each learned policy; ``seed`` their seed
            (and OMPL's, and the current's phase when it is discretised).
        approx_episodes: training episodes of ``"linear-q"`` (default
            :data:`mqteach.driftworld.approximate.EPISODES`); steer: how its controller
            flies a move (:data:`mqteach.driftworld.approximate_policy.STEERS`; default
            None: :func:`~mqteach.driftworld.approximate_policy.steering` by the strength).
        training_seeds: None (one policy per strategy, trained with ``seed``), or
            the training seeds: one policy per strategy and seed, labelled
            ``"<strategy> (seed <s>)"``.
        robot: the Robot (its top speed sets the grid drift's probability).
        replan_every: s, the replanning period.
        ompl_planner, ompl_iterations: the OMPL planner and its iteration budget
            (None: the planner's default budget).
        skip_unavailable: leave out the controllers that cannot be built here
            (:func:`unavailable`: OMPL without its wheel) instead of failing when
            they are built; ``left_out`` maps each one left out to the reason.
        jobs: worker processes that train a strength's policies side by side
            (:func:`mqteach.parallel.run_tasks`; -1: one per core). Each run has its
            own seed, so the policies are the same for every ``jobs``.

    Attributes:
        include: the entries built, in order (without those left out).
        left_out: label -> why it was left out (empty unless ``skip_unavailable``).
        trained: ``(label, strength)`` (or ``(label, strength, training seed)``) ->
            the TrainResult or the DP Solution behind each policy.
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
        skip_unavailable: bool = False,
        training_seeds=None,
        approx_episodes: int | None = None,
        jobs: int = 1,
        steer: str | None = None,
    ):
        allowed = (*STATIC, *LEARNED, *APPROXIMATE, "optimal")
        include = tuple(include)
        bad = [c for c in include if c not in allowed]
        if bad or not include:
            raise ValueError(
                f"include must list controllers among {list(allowed)}, got {_show(include)}"
            )
        make_current(current, world, 0.0)  # validate the name now
        skip_unavailable = check_flag("skip_unavailable", skip_unavailable)
        self.jobs = check_jobs("jobs", jobs)
        from ..learn.learner import check_run_memory

        episodes = check_positive_int("episodes", episodes)
        check_run_memory(episodes)
        seed = check_seed("seed", seed)
        replan_every = check_real("replan_every", replan_every, 0.0, low_open=True, unit="s")
        if ompl_iterations is not None:
            ompl_iterations = check_positive_int("ompl_iterations", ompl_iterations)
        self.left_out: dict[str, str] = {}
        if skip_unavailable:
            for label in include:
                why = unavailable(label)
                if why is not None:
                    self.left_out[label] = why
            include = tuple(c for c in include if c not in self.left_out)
            if not include:
                raise ValueError(f"include holds no controller buildable here: {self.left_out}")
        self.world, self.current, self.include = world, current, include
        self.weights = tuple(check_weights(weights, 2))
        self.episodes, self.seed = episodes, seed
        self.approx_episodes = approx_episodes
        from .approximate_policy import STEERS

        if steer is not None and steer not in STEERS:
            raise ValueError(f"steer must be None or one of {STEERS}, got {_show(steer)}")
        self.steer = steer
        if training_seeds is not None:
            if isinstance(training_seeds, str | bytes) or not hasattr(training_seeds, "__iter__"):
                raise TypeError(
                    "training_seeds must be None or a list of seeds (ints >= 0), "
                    f"got {_show(training_seeds)}"
                )
            training_seeds = tuple(check_seed("training_seeds", t) for t in training_seeds)
            if not training_seeds or len(set(training_seeds)) != len(training_seeds):
                raise ValueError(
                    f"training_seeds must be distinct and at least one, got {training_seeds}"
                )
        self.training_seeds = training_seeds
        self.robot = Robot() if robot is None else robot
        if not isinstance(self.robot, Robot):
            raise TypeError(f"robot must be a Robot or None, got {_show(robot)}")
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

    def _runs(self, strength: float) -> list:
        """The learned and optimal runs at ``strength``: (key in ``self.trained``, its first
        entry the strategy; training seed; controller label)."""
        wanted = [c for c in self.include if c in (*LEARNED, *APPROXIMATE, "optimal")]
        runs = []
        for label in wanted:
            if label == "optimal" or self.training_seeds is None:
                runs.append(((label, strength), self.seed, label))
            else:
                runs += [
                    ((label, strength, t), t, f"{label} (seed {t})") for t in self.training_seeds
                ]
        return runs

    def prepare(self, strengths) -> None:
        """Train every learned and optimal entry at every strength of ``strengths`` in one
        batch, ``jobs`` at a time, the linear learner's runs first (the longest); calling
        the lineup at those strengths then trains nothing. The same policies as calling it
        strength by strength, where each strength's batch waits for its slowest run."""
        batch = [
            (float(s), key, seed)
            for s in check_strengths(strengths)
            for key, seed, _ in self._runs(float(s))
        ]
        batch.sort(key=lambda run: run[1][0] not in APPROXIMATE)  # stable: in order otherwise
        self._train(batch)

    def policies(self, strength: float) -> dict:
        """label -> LearnedPolicy for the learned and optimal entries at ``strength``."""
        out = {}
        runs = self._runs(strength)
        self._train([(strength, key, seed) for key, seed, _ in runs])
        for key, _, name in runs:
            res = self.trained[key]
            if key[0] in APPROXIMATE:
                from .approximate_policy import ApproximatePolicy, steering

                steer = steering(strength, self.robot) if self.steer is None else self.steer
                out[name] = ApproximatePolicy(
                    res.W, res.features, self.weights, label=name, steer=steer
                )
            else:
                out[name] = LearnedPolicy(res.Q, self.weights, world=self.world, label=name)
        return out

    def _train(self, batch) -> None:
        """Fill ``self.trained`` for the runs ``(strength, key, seed)`` not trained yet
        (``key[0]`` the strategy), ``self.jobs`` at a time."""
        from ..parallel import run_tasks

        missing = [(s, key, seed) for s, key, seed in batch if key not in self.trained]
        tasks = [
            (key[0], seed, self.world, self.current, s, self.grid_for(s), self.weights,
             self.episodes, self.approx_episodes, self.robot)
            for s, key, seed in missing
        ]  # fmt: skip
        for (_, key, _), result in zip(missing, run_tasks(_solve, tasks, self.jobs), strict=True):
            self.trained[key] = result

    def __call__(self, strength: float) -> dict:
        static = self._static_controllers()
        learned = self.policies(float(strength))
        out = {}
        for label in self.include:
            if label in static:
                out[label] = static[label]
            else:
                out.update((k, c) for k, c in learned.items() if strategy_of(k) == label)
        return out


def _solve(label, seed, world, current, strength, grid, weights, episodes, approx_episodes, robot):
    """The TrainResult (or DP Solution) of one entry: a task of :meth:`Lineup._train`."""
    if label in APPROXIMATE:
        from .approximate import EPISODES, train_approximate

        result, _ = train_approximate(
            world,
            current,
            strength,
            weights=weights,
            seed=seed,
            episodes=EPISODES if approx_episodes is None else approx_episodes,
            robot=robot,
        )
        return result
    if label == "optimal":
        from ..exact.dp import value_iteration

        return value_iteration(grid.mdp, weights)
    from ..learn.learner import train

    return train(grid, weights=weights, strategy=label, episodes=episodes, seed=seed)


def strategy_of(label: str) -> str:
    """The entry a controller's label belongs to: ``"softmax (seed 3)"`` -> ``"softmax"``
    (a label without a training seed is returned as it is)."""
    head, sep, tail = label.rpartition(" (seed ")
    return head if sep and tail.endswith(")") and tail[:-1].lstrip("-").isdigit() else label


def pooled(rows: list[dict]) -> list[dict]:
    """Rows of :func:`~mqteach.driftworld.evaluate.evaluate` with each learned policy's
    label replaced by its strategy (``"softmax (seed 3)"`` -> ``"softmax"``, kept as
    ``"policy"``): :func:`~mqteach.driftworld.evaluate.summarise` then pools a strategy's
    episodes over its training seeds."""
    return [
        {**r, "controller": strategy_of(r["controller"]), "policy": r["controller"]} for r in rows
    ]

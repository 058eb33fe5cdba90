"""Linear vector Q-learning in the drift world: where it trains, and how its policy drives.

The learner is :func:`mqteach.learn.approx.train_linear` over tile-coded positions
(:class:`mqteach.learn.features.TileCoder`); this module gives its default features of the
drift world (:func:`drift_features`) and trains it there (:func:`train_approximate`).

The training environment is :class:`mqteach.driftworld.kinematic.KinematicDrift`, the
controller :class:`mqteach.driftworld.approximate_policy.ApproximatePolicy`;
:class:`mqteach.driftworld.plain_drift.PlainDrift` gives the model the plain calls of a
training loop written in NumPy (notebook 07's).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from ..learn.approx import LINEAR_STRATEGY
from ..learn.config import DEFAULT_WEIGHTS
from ..validation import check_seed
from .approximate_policy import ApproximatePolicy
from .kinematic import KinematicDrift
from .robot import Robot

TILE = 4.0  # m, the side of a coarse tile (the default of train_approximate)
TILINGS = 8
EPISODES = 400
MAX_MOVES = 150  # one-second moves per training episode (the continuous world's time limit)
ALPHA = 0.3  # before the division by the 9 active features
REPLAY_EVERY, REPLAY_SWEEPS, REPLAY_ALPHA = 10, 10, 0.7  # train_approximate's Replay
# The discount of the drift world's learner: a horizon 1 / (1 - gamma) of about 33 moves, the
# length of the DP policy's route in one-second moves (34-38 s in pymunk at 0-3 m/s), where
# the grid's 0.95 (20 moves) taught slow routes in strong currents. Measured (30 water seeds,
# 5 training seeds, docs/drift-world.md): at 3 m/s 0.95 arrived in 72 %, 0.97 in 91 %, 0.98
# in 93 % and 0.99 in 95 % (3.6, 3.6, 3.4, 3.7 collisions per episode); in still water
# 0.98 collided 0.76 times per episode where 0.95 and 0.97 never did.
GAMMA = 0.97


def drift_features(world, tile: float = TILE, tilings: int = TILINGS):
    """The linear learner's default features of a position: one feature per cell of the
    world's grid (a tile coding of one tiling of cell-size tiles) next to ``tilings``
    tilings of ``tile`` m tiles (:class:`mqteach.learn.features.Concat`; 1 + 8 active).
    The cells resolve what the grid's DP policy resolves (hazard zones two cells wide);
    the coarse tiles generalise each update over the neighbouring cells."""
    from ..learn.features import Concat, TileCoder

    return Concat(
        TileCoder.of_world(world, tile=world.cell_size, tilings=1),
        TileCoder.of_world(world, tile=tile, tilings=tilings),
    )


def raster_features(world, tile: float = TILE, tilings: int = TILINGS):
    """:func:`drift_features` read off the 0.5 m raster of
    :class:`mqteach.learn.features.Sampled` where every edge of its tiles lies on that
    raster (1 m cells and 8 tilings of 4 m tiles do): the same features at every position
    inside the walls, found by one lookup instead of nine floors (a training run about a
    sixth faster, the same weights bit for bit: tests/test_features_sampled.py). Other
    tiles and tilings: :func:`drift_features` itself. Built once per box and tiling."""
    from ..learn.features import SIDE

    coded = drift_features(world, tile=tile, tilings=tilings)
    if not all(coder.edges_on(SIDE) for coder in coded.maps):
        return coded
    return _raster(world.width, world.height, world.cell_size, float(tile), int(tilings))


@lru_cache(maxsize=8)
def _raster(width: float, height: float, cell: float, tile: float, tilings: int):
    from types import SimpleNamespace

    from ..learn.features import Sampled, dense

    box = SimpleNamespace(width=width, height=height, cell_size=cell)
    f = drift_features(box, tile=tile, tilings=tilings)
    sampled = Sampled.of(lambda x, y: dense(f, x, y), box)
    sampled.index.flags.writeable = sampled.value.flags.writeable = False  # shared by runs
    return sampled


def train_approximate(
    world,
    current: str = "double-gyre",
    strength: float = 1.0,
    weights=DEFAULT_WEIGHTS,
    seed: int = 0,
    episodes: int = EPISODES,
    alpha: float = ALPHA,
    tile: float = TILE,
    tilings: int = TILINGS,
    strategy=LINEAR_STRATEGY,
    gamma: float = GAMMA,
    max_steps: int = MAX_MOVES,
    robot: Robot | None = None,
    progress: bool = False,
    label: str = "linear-q",
    features=None,
    replay="default",
    steer: str | None = None,
):
    """Train linear vector Q-learning on :class:`KinematicDrift` and return
    ``(result, controller)``: the :class:`~mqteach.learn.approx.LinearResult` and the
    :class:`ApproximatePolicy` that drives its greedy policy in pymunk. ``seed`` seeds
    both the training currents and the learner. ``features``: a feature map of (x, y)
    (default :func:`drift_features` with ``tile`` and ``tilings``, read off the raster:
    :func:`raster_features`); ``replay``: a
    :class:`mqteach.learn.replay.Replay` (default every 10 episodes 10 sweeps of step 0.7)
    or None (the one-sample update alone); ``steer``: how the controller flies a move
    (:data:`~mqteach.driftworld.approximate_policy.STEERS`; default None:
    :func:`~mqteach.driftworld.approximate_policy.steering` of ``strength``)."""
    from ..learn.approx import train_linear
    from ..learn.replay import Replay
    from .approximate_policy import STEERS, steering

    if steer is not None and steer not in STEERS:
        raise ValueError(f"steer must be None or one of {STEERS}, got {steer!r}")
    env = KinematicDrift(world, current, strength, robot=robot, seed=seed)
    if features is None:
        features = raster_features(world, tile=tile, tilings=tilings)
    if isinstance(replay, str) and replay == "default":
        replay = Replay(REPLAY_EVERY, REPLAY_SWEEPS, REPLAY_ALPHA)
    result = train_linear(
        env,
        features,
        weights=weights,
        strategy=strategy,
        episodes=episodes,
        alpha=alpha,
        gamma=gamma,
        seed=seed,
        max_steps=max_steps,
        replay=replay,
        progress=progress,
    )
    if steer is None:
        steer = steering(strength, env.robot)
    return result, ApproximatePolicy(result.W, features, weights, label=label, steer=steer)


def arrivals(
    world,
    features,
    strength: float = 2.0,
    seed: int = 0,
    water_seeds=range(20),
    current: str = "double-gyre",
    episodes: int = EPISODES,
) -> np.ndarray:
    """Train the library's linear learner over ``features`` (:func:`train_approximate`,
    training seed ``seed``, ``episodes`` episodes) and fly its policy in pymunk once per
    water seed: the (n,) booleans "arrived" (notebook 07's last question is graded by
    their mean, on seeds the student does not see)."""
    from .currents import make_current
    from .simulate import simulate

    water = [check_seed("water_seeds", s) for s in water_seeds]
    if not water:
        raise ValueError("water_seeds must hold at least one seed, got none")
    _, policy = train_approximate(
        world, current, strength, seed=seed, episodes=episodes, features=features
    )
    return np.array(
        [
            bool(
                simulate(
                    world, make_current(current, world, strength, seed=s), policy, seed=s
                ).metrics["success"]
            )
            for s in water
        ]
    )


__all__ = ["arrivals", "drift_features", "raster_features", "train_approximate"]

"""Ocean current fields for the drift world: water velocity u(x, y, t) in m/s.

Coordinates are those of :class:`mqteach.model.continuous.ContinuousWorld`: x east, y
south (like grid rows), metres. Every field has one ``strength`` (its peak speed,
m/s) and a seeded gust: a spatially uniform Ornstein-Uhlenbeck velocity

    dg = -g / tau dt + sigma sqrt(2 / tau) dW,   sigma = gust * strength,

sampled once per ``seed`` on a fixed time grid and interpolated linearly, so a
current is a pure function of (x, y, t) once made: every controller evaluated with
the same seed meets exactly the same water.

Fields (``make_current(name, world, strength, seed=...)``):

* ``"uniform"``: a stream of speed ``strength`` heading ``direction`` (default
  north, like the grid's current).
* ``"vortex"``: a Rankine vortex at the world's centre, peak speed ``strength`` on
  the core radius, solid rotation inside, u_theta ~ 1/r outside.
* ``"double-gyre"``: the time-periodic double gyre of Shadden, Lekien and Marsden
  (2005), Physica D 212, 271-304, the standard test field of ocean path planning:

      psi(x, y, t) = A sin(pi f(x, t)) sin(pi y),   f = a(t) x^2 + b(t) x,
      a = eps sin(omega t),  b = 1 - 2 eps sin(omega t),
      u = -d psi / dy,  v = d psi / dx,

  on [0, 2] x [0, 1] with A = 0.1, eps = 0.25, omega = 2 pi / 10 (their values),
  stretched onto the world (its y up, ours south) and scaled so that its peak
  speed over space and time is ``strength``; one period lasts ``period`` seconds
  and the phase at t = 0 is drawn from the seed.
* ``"grid-drift"``: the grid's own current made continuous: in each cell the water
  flows along the cell's drift (drow, dcol) at ``strength`` m/s per cell of drift
  (the northward band of :func:`mqteach.model.maps.wei_ni_2019`).
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np

from ..validation import (
    _show,
    check_finite_array,
    check_flag,
    check_point,
    check_real,
    check_seed,
    short_repr,
)

CURRENTS = ("uniform", "vortex", "double-gyre", "grid-drift")

# Shadden, Lekien and Marsden (2005), section 6.1.
GYRE_A = 0.1
GYRE_EPS = 0.25
GYRE_OMEGA = 2 * math.pi / 10
GYRE_PERIOD_S = 30.0  # seconds per nondimensional period 2 pi / omega (the project's choice)

GUST = 0.2  # gust standard deviation, as a fraction of the strength
GUST_TAU = 2.0  # gust correlation time, seconds
GUST_DT = 0.25  # time grid of the sampled gust, seconds
GUST_HORIZON = 600.0  # gust samples cover [0, GUST_HORIZON] s; held constant after

# The fastest current any field takes, m/s: ten times the default robot's top speed (the
# fastest ocean currents run at about 2.5 m/s); beyond it the simulation means nothing.
MAX_STRENGTH = 10.0
MAX_GUST = 1.0  # the gust's standard deviation at most the strength itself
GYRE_MAX_EPS = 0.5  # beyond it the gyre's x stretch f(x, t) folds over (df/dx < 0)
MIN_PERIOD = 1.0  # s: the gyre's period at least twenty steps of the simulator

DIRECTIONS = {"north": (0.0, -1.0), "south": (0.0, 1.0), "east": (1.0, 0.0), "west": (-1.0, 0.0)}


class Current:
    """A water velocity field with seeded gusts; subclasses give the base field.

    ``seed`` (default 0, like :func:`~mqteach.driftworld.simulate.simulate`) fixes
    the gusts and any random phase: the same seed, the same water. None draws fresh
    entropy from the operating system (a different current on every call).

    ``velocity(x, y, t)`` is the fast scalar path the simulator calls each step;
    ``field(X, Y, t)`` evaluates the same formulas on arrays (for drawing).
    """

    name = "current"

    def __init__(self, world, strength, seed=0, gust: float = GUST):
        self.world = world
        self.strength = check_strength(strength)
        self.gust = check_real("gust", gust, 0.0, MAX_GUST)
        self.seed = check_seed("seed", seed, allow_none=True)
        rng = np.random.default_rng(seed)
        self._phase_rng, gust_rng = rng.spawn(2)
        sigma = self.gust * self.strength
        n = int(GUST_HORIZON / GUST_DT) + 1
        # Exact OU transition over GUST_DT: g' = g e^{-dt/tau} + sigma sqrt(1 - e^{-2 dt/tau}) N.
        decay = math.exp(-GUST_DT / GUST_TAU)
        kick = sigma * math.sqrt(1.0 - decay**2)
        noise = gust_rng.standard_normal((n, 2)).tolist()
        gu, gv = sigma * noise[0][0], sigma * noise[0][1]  # the stationary distribution
        g = [(gu, gv)]
        for nu, nv in noise[1:]:  # floats, not array rows: the same IEEE sums, 6x faster
            gu, gv = decay * gu + kick * nu, decay * gv + kick * nv
            g.append((gu, gv))
        self._gust = g
        self._gust_arr = np.array(g)

    def gust_at(self, t: float) -> tuple[float, float]:
        """The uniform gust velocity at time t >= 0 s (linear interpolation of the samples)."""
        return self._gust_at(check_time(t))

    def _gust_at(self, t: float) -> tuple[float, float]:
        s = t / GUST_DT
        i = int(s)
        if i >= len(self._gust) - 1:
            return tuple(self._gust[-1])
        f = s - i
        g0, g1 = self._gust[i], self._gust[i + 1]
        return (g0[0] + f * (g1[0] - g0[0]), g0[1] + f * (g1[1] - g0[1]))

    def velocity(self, x: float, y: float, t: float) -> tuple[float, float]:
        """The water velocity (u, v) at one point (x, y finite, m) and time t >= 0 s,
        gust included."""
        x, y = check_real("x", x), check_real("y", y)
        return self._velocity(x, y, check_time(t))

    def _velocity(self, x: float, y: float, t: float) -> tuple[float, float]:
        """:meth:`velocity` without the checks: the simulator's path, every step."""
        u, v = self._base(x, y, t, math)
        gu, gv = self._gust_at(t)
        return (u + gu, v + gv)

    def field(self, X, Y, t: float = 0.0, gust: bool = True):
        """(U, V) arrays on the points (X, Y) (finite, m) at time t >= 0 s (same formulas
        as velocity); ``gust`` False leaves the gust out."""
        t, gust = check_time(t), check_flag("gust", gust)
        X, Y = np.broadcast_arrays(check_finite_array("X", X), check_finite_array("Y", Y))
        U, V = self._base(X, Y, t, np)
        U, V = U + np.zeros(X.shape), V + np.zeros(X.shape)
        if gust:
            gu, gv = self._gust_at(t)
            U, V = U + gu, V + gv
        return U, V

    def _base(self, x, y, t, xp):
        raise NotImplementedError

    def __repr__(self) -> str:
        return (
            f"{type(self).__name__}(strength={self.strength}, gust={self.gust}, seed={self.seed})"
        )


class Uniform(Current):
    """A uniform stream of speed ``strength`` heading ``direction``."""

    name = "uniform"

    def __init__(self, world, strength, seed=0, gust=GUST, direction="north"):
        super().__init__(world, strength, seed, gust)
        if isinstance(direction, str):
            if direction not in DIRECTIONS:
                raise ValueError(
                    f"direction must be one of {sorted(DIRECTIONS)} or an (x, y) vector, "
                    f"got {direction!r}"
                )
            d = DIRECTIONS[direction]
        else:
            d = np.asarray(direction, dtype=float)
            if d.shape != (2,) or not np.all(np.isfinite(d)) or not np.hypot(*d) > 0:
                raise ValueError(
                    f"direction must be a non-zero (x, y) vector or a name, got {_show(direction)}"
                )
            d = tuple(d / np.hypot(*d))
        self.direction = (float(d[0]), float(d[1]))
        self._u = self.strength * self.direction[0]
        self._v = self.strength * self.direction[1]

    def _base(self, x, y, t, xp):
        return self._u, self._v


class Vortex(Current):
    """A Rankine vortex: u_theta = strength r / rc inside the core, strength rc / r outside.

    ``clockwise`` as seen on the map (y south, drawn with the y axis inverted).
    """

    name = "vortex"

    def __init__(self, world, strength, seed=0, gust=GUST, centre=None, core=None, clockwise=True):
        super().__init__(world, strength, seed, gust)
        box = (0.0, 0.0, world.width, world.height)
        self.centre = (
            (world.width / 2, world.height / 2)
            if centre is None
            else check_point("centre", centre, box)
        )
        self.core = (
            0.25 * min(world.width, world.height)
            if core is None
            else check_real("core", core, 0.0, math.hypot(world.width, world.height), low_open=True)
        )
        self.clockwise = check_flag("clockwise", clockwise)
        # On a map drawn with y south, (dx, dy) -> (-dy, dx) turns clockwise.
        self._sense = 1.0 if self.clockwise else -1.0

    def _base(self, x, y, t, xp):
        dx, dy = x - self.centre[0], y - self.centre[1]
        r2 = dx * dx + dy * dy
        rc2 = self.core * self.core
        # u_theta / r: strength / rc inside the core, strength rc / r^2 outside
        if xp is math:
            k = self.strength / self.core if r2 <= rc2 else self.strength * self.core / r2
        else:
            k = np.where(
                r2 <= rc2,
                self.strength / self.core,
                self.strength * self.core / np.maximum(r2, rc2),
            )
        s = self._sense * k
        return -s * dy, s * dx


class DoubleGyre(Current):
    """The double gyre of Shadden, Lekien and Marsden (2005) (see the module docstring)."""

    name = "double-gyre"

    def __init__(self, world, strength, seed=0, gust=GUST, period=GYRE_PERIOD_S, eps=GYRE_EPS):
        super().__init__(world, strength, seed, gust)
        self.period = check_real("period", period, MIN_PERIOD)
        self.eps = check_real("eps", eps, 0.0, GYRE_MAX_EPS)
        self.phase = float(self._phase_rng.uniform(0.0, 2 * math.pi))
        self._lx = world.width / 2.0  # metres per nondimensional x unit
        self._ly = world.height  # metres per nondimensional y unit
        # Peak speed over space and time: with |df/dx| <= 1 + 2 eps,
        # |u|^2 lx^2 + |v|^2 ly^2 <= (pi A)^2 max(lx, ly (1 + 2 eps))^2, attained at
        # y = 1/2 on the west wall (or mid-way along a wall when lx is the larger).
        self._scale = self.strength / (
            math.pi * GYRE_A * max(self._lx, self._ly * (1 + 2 * self.eps))
        )

    def _base(self, x, y, t, xp):
        xs = x / self._lx
        ys = 1.0 - y / self._ly  # the paper's y points up, ours south
        # omega t_nd with t_nd = t (2 pi / omega) / period: one period every `period` seconds
        st = math.sin(2 * math.pi * t / self.period + self.phase)
        a = self.eps * st
        b = 1.0 - 2.0 * self.eps * st
        f = a * xs * xs + b * xs
        dfdx = 2.0 * a * xs + b
        pa = math.pi * GYRE_A
        u = -pa * xp.sin(math.pi * f) * xp.cos(math.pi * ys)
        v = pa * xp.cos(math.pi * f) * xp.sin(math.pi * ys) * dfdx
        # Back to metres per second; v flips sign with the y axis.
        return self._scale * self._lx * u, -self._scale * self._ly * v


class GridDrift(Current):
    """The grid's own current: in cell (r, c) the water moves by ``strength`` m/s per
    cell of the grid's drift (drow, dcol), i.e. velocity (dcol, drow) * strength."""

    name = "grid-drift"

    def __init__(self, world, strength, seed=0, gust=GUST):
        super().__init__(world, strength, seed, gust)
        drift = np.asarray(world.grid.drift, dtype=float)
        self._u_cell = self.strength * drift[..., 1]
        self._v_cell = self.strength * drift[..., 0]
        self._u_list = self._u_cell.tolist()
        self._v_list = self._v_cell.tolist()
        self._H, self._W = world.grid.shape
        self._cs = world.cell_size

    def _base(self, x, y, t, xp):
        if xp is math:
            r = min(max(int(y / self._cs), 0), self._H - 1)
            c = min(max(int(x / self._cs), 0), self._W - 1)
            return self._u_list[r][c], self._v_list[r][c]
        r = np.clip(np.floor(y / self._cs).astype(int), 0, self._H - 1)
        c = np.clip(np.floor(x / self._cs).astype(int), 0, self._W - 1)
        return self._u_cell[r, c], self._v_cell[r, c]


_CLASSES = {cls.name: cls for cls in (Uniform, Vortex, DoubleGyre, GridDrift)}


def make_current(name: str, world, strength, seed=0, **options) -> Current:
    """The current ``name`` (one of :data:`CURRENTS`) over ``world`` at ``strength`` m/s.

    ``seed`` (default 0; None for fresh OS entropy) fixes the gusts (and the double
    gyre's phase); ``options`` go to the
    field's class (``gust``, ``direction``, ``centre``, ``core``, ``period``, ...).
    """
    from ..model.continuous import ContinuousWorld

    if not isinstance(name, str) or name not in _CLASSES:
        raise ValueError(f"current must be one of {list(CURRENTS)}, got {_show(name)}")
    if not isinstance(world, ContinuousWorld):
        raise TypeError(f"world must be a ContinuousWorld, got {type(world).__name__}")
    check_strength(strength)
    return _CLASSES[name](world, strength, seed=seed, **options)


def check_strength(strength) -> float:
    """A current's peak speed: a finite number in [0, :data:`MAX_STRENGTH`] m/s."""
    return check_real("strength", strength, 0.0, MAX_STRENGTH, unit="m/s")


def check_strengths(strengths) -> list[float]:
    """A non-empty iterable of current speeds, each as :func:`check_strength`."""
    allowed = "an iterable of current speeds (finite numbers >= 0, m/s)"
    if isinstance(strengths, str | bytes) or not isinstance(strengths, Iterable):
        raise TypeError(f"strengths must be {allowed}, got {short_repr(strengths)}")
    out = [check_strength(s) for s in strengths]
    if not out:
        raise ValueError("strengths must not be empty")
    return out


def check_time(t) -> float:
    """A time of the simulation: a finite number >= 0 s (the episode starts at 0)."""
    return check_real("t", t, 0.0, unit="s")

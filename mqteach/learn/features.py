"""Feature maps phi(x) for linear function approximation, Q(x, a) = W_a phi(x).

A feature map turns a state into a vector of d numbers. Each map here returns it
*sparse*, as ``(index, value)``: the positions of the features that are not zero and
their values (``dense(feature_map, x)`` gives the whole (d,) vector). Three maps:

* :class:`TileCoder` of a position (x, y) in a box [0, width] x [0, height] (metres,
  the coordinates of :class:`mqteach.model.continuous.ContinuousWorld`): ``tilings`` grids of
  square tiles of side ``tile``, each shifted by a fraction of a tile, tiling k by
  (k / n, 3k / n mod 1) tiles in (x, y) (Sutton and Barto 2018, section 9.5.4: the
  asymmetric offsets (1, 3)). In every tiling the position lies in exactly one tile,
  so exactly ``tilings`` features are 1 and all others 0, wherever the robot is.
* :class:`RBF`: Gaussian bumps on a regular grid of centres,
  ``phi_i = exp(-|x - c_i|^2 / (2 sigma^2))``, normalised to sum to 1 (a smooth
  weighting of neighbouring centres); every feature is active, most nearly zero.
* :class:`OneHot`: feature s is 1 in state s of a finite MDP: Q(s, a) = W_a[:, s],
  the table of notebook 02 written as a linear map.
* :class:`Sampled`: any map of a position read off a raster of squares (the features of
  each square's centre, held over the square), stored sparse: what notebook 07's judge
  trains on, from a student's features sampled in the sandbox.

Why tile coding for the drift world: the active count is a constant n (so the step
size alpha / n of :func:`mqteach.learn.approx.step_size` is a constant too), an update
touches n weights per objective instead of all d (fast in plain Python), and the
resolution is the tile divided by the number of tilings (0.5 m with 4 m tiles and 8
tilings) while each update generalises over a whole tile. Gaussian RBFs are smoother
but touch every weight; the tests check both.

Tile edges: a position exactly on an edge belongs to the tile that starts there
(``floor``); a position on the far border stays in the last tile of each tiling,
since every tiling has ``ceil(side / tile) + 1`` tiles per axis. Positions outside the
box are clipped onto its border (the walls of the world keep the robot inside anyway).
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from ..validation import check_real, short_repr


def _count(name: str, value, low: int = 1) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        raise TypeError(f"{name} must be an integer >= {low}, got {short_repr(value)}")
    if value < low:
        raise ValueError(f"{name} must be an integer >= {low}, got {value!r}")
    return int(value)


def _position(x, y) -> tuple[float, float]:
    try:
        x, y = float(x), float(y)
    except (TypeError, ValueError):
        raise TypeError(f"(x, y) must be two numbers (metres), got {short_repr((x, y))}") from None
    if not (math.isfinite(x) and math.isfinite(y)):
        raise ValueError(f"(x, y) must be finite metres, got {(x, y)!r}")
    return x, y


def tile_indices(x: float, y: float, tile: float, tiles: int, tilings: int) -> list[int]:
    """The active feature of each tiling: ``k T^2 + row T + col`` for tiling k, with

        col = floor(x / tile + (k / n) mod 1),   row = floor(y / tile + (3k / n) mod 1),

    ``n`` = ``tilings`` and ``T`` = ``tiles`` per axis. Plain Python (the inner loop);
    positions already clipped into the box. The notebook's question 1 is this function.
    """
    xs, ys, floor = x / tile, y / tile, math.floor
    return [
        k * tiles * tiles + floor(ys + oy) * tiles + floor(xs + ox)
        for k, (ox, oy) in enumerate(_offsets(tilings))
    ]


@lru_cache(maxsize=16)
def _offsets(tilings: int) -> tuple[tuple[float, float], ...]:
    """((k / n) mod 1, (3k / n) mod 1) for k = 0..n-1: tile_indices' offsets, once per n
    (the same floats, so the same indices; a training run calls it every step)."""
    return tuple(((k / tilings) % 1.0, (3 * k / tilings) % 1.0) for k in range(tilings))


class TileCoder:
    """Tile coding of a position in [0, width] x [0, height] (see the module docstring).

    Args:
        width, height: the box, metres (> 0).
        tile: the side of a tile, metres (> 0).
        tilings: the number of shifted tilings n (>= 1): the number of active features.

    Attributes:
        tiles: tiles per axis in every tiling, ``ceil(max(width, height) / tile) + 1``.
        n_features: d = ``tilings * tiles**2``.
        n_active: ``tilings``, for every position.
    """

    def __init__(self, width: float, height: float, tile: float = 4.0, tilings: int = 8):
        self.width = check_real("width", width, 0.0, low_open=True)
        self.height = check_real("height", height, 0.0, low_open=True)
        self.tile = check_real("tile", tile, 0.0, low_open=True)
        self.tilings = _count("tilings", tilings)
        self.tiles = math.ceil(max(self.width, self.height) / self.tile) + 1
        self.n_features = self.tilings * self.tiles**2
        self.n_active = self.tilings
        self._ones = np.ones(self.tilings)

    @classmethod
    def of_world(cls, world, tile: float = 4.0, tilings: int = 8) -> TileCoder:
        """The tile coder of a ContinuousWorld's box."""
        return cls(world.width, world.height, tile=tile, tilings=tilings)

    def edges_on(self, side: float) -> bool:
        """Whether every tile edge of every tiling lies on a raster of ``side`` m squares
        (the tile and each tiling's offset, :func:`tile_indices`, whole multiples of it)."""
        lengths = [self.tile] + [o * self.tile for pair in _offsets(self.tilings) for o in pair]
        return all(float(v / side).is_integer() for v in lengths)

    def indices(self, x: float, y: float) -> np.ndarray:
        """(tilings,) int: the active features of (x, y), clipped into the box."""
        x, y = _position(x, y)
        return np.array(self._indices(x, y), dtype=np.int64)

    def _indices(self, x: float, y: float) -> list[int]:
        x = min(max(x, 0.0), self.width)
        y = min(max(y, 0.0), self.height)
        return tile_indices(x, y, self.tile, self.tiles, self.tilings)

    def __call__(self, x: float, y: float):
        """``(index, value)``: the active features (an int array) and their values (all 1)."""
        return np.array(self._indices(x, y), dtype=np.int64), self._ones

    def __repr__(self) -> str:
        return (
            f"TileCoder({self.width:g} m x {self.height:g} m, tile {self.tile:g} m, "
            f"{self.tilings} tilings, {self.n_features} features)"
        )


class RBF:
    """Normalised Gaussian radial basis functions on a grid of centres.

    Args:
        width, height: the box, metres (> 0).
        spacing: metres between neighbouring centres (> 0); centres at
            ``(i + 0.5) * spacing`` along each axis, as many as fit the box (at least 1).
        sigma: the width of each bump, metres (default: ``spacing``).

    ``phi(x) = g(x) / sum_i g_i(x)`` with ``g_i = exp(-|x - c_i|^2 / (2 sigma^2))``;
    the features sum to 1 everywhere (the sum of the bumps never vanishes: each is
    computed relative to the nearest centre's, which is exp(0) = 1).
    """

    def __init__(self, width: float, height: float, spacing: float = 2.0, sigma=None):
        self.width = check_real("width", width, 0.0, low_open=True)
        self.height = check_real("height", height, 0.0, low_open=True)
        self.spacing = check_real("spacing", spacing, 0.0, low_open=True)
        self.sigma = (
            self.spacing if sigma is None else check_real("sigma", sigma, 0.0, low_open=True)
        )
        nx = max(1, round(self.width / self.spacing))
        ny = max(1, round(self.height / self.spacing))
        cx = (np.arange(nx) + 0.5) * self.width / nx
        cy = (np.arange(ny) + 0.5) * self.height / ny
        X, Y = np.meshgrid(cx, cy)  # row-major: centre index = row * nx + col
        self.centres = np.column_stack([X.ravel(), Y.ravel()])
        self.n_features = len(self.centres)
        self.n_active = self.n_features
        self._index = np.arange(self.n_features)

    def values(self, x: float, y: float) -> np.ndarray:
        """(d,) the normalised bumps at (x, y)."""
        x, y = _position(x, y)
        d2 = (self.centres[:, 0] - x) ** 2 + (self.centres[:, 1] - y) ** 2
        g = np.exp(-(d2 - d2.min()) / (2.0 * self.sigma**2))
        return g / g.sum()

    def __call__(self, x: float, y: float):
        return self._index, self.values(x, y)

    def __repr__(self) -> str:
        return f"RBF({self.n_features} centres, spacing {self.spacing:g} m, sigma {self.sigma:g} m)"


class OneHot:
    """Feature s of state s: the tabular case as a linear map (``n_states`` features)."""

    def __init__(self, n_states: int):
        self.n_features = _count("n_states", n_states)
        self.n_active = 1
        self._one = np.ones(1)

    def __call__(self, s):
        if isinstance(s, bool) or not isinstance(s, int | np.integer):
            raise TypeError(f"s must be a state number, got {short_repr(s)}")
        if not 0 <= s < self.n_features:
            raise ValueError(f"s must be in [0, {self.n_features}), got {s!r}")
        return [int(s)], self._one

    def __repr__(self) -> str:
        return f"OneHot({self.n_features} states)"


class Concat:
    """Several feature maps side by side: phi(x) = (phi_1(x), phi_2(x), ...).

    ``Concat(TileCoder.of_world(world, 1.0, 1), TileCoder.of_world(world, 4.0, 8))`` is
    the drift world's default: one feature per 1 m cell (the grid's resolution: the
    DP table is one such weight vector) and 4 m tiles that generalise over
    neighbouring cells. Feature j of map k is feature ``offset_k + j``.
    """

    def __init__(self, *maps):
        if not maps:
            raise ValueError("Concat needs at least one feature map, got none")
        for f in maps:
            if not callable(f) or not isinstance(getattr(f, "n_features", None), int):
                raise TypeError(
                    f"every map must be a feature map with n_features, got {short_repr(f)}"
                )
        self.maps = maps
        sizes = [f.n_features for f in maps]
        self.offsets = [int(o) for o in np.cumsum([0, *sizes[:-1]])]
        self.n_features = int(sum(sizes))
        actives = [getattr(f, "n_active", None) for f in maps]
        self.n_active = sum(actives) if all(isinstance(k, int) for k in actives) else None

    def __call__(self, *state):
        parts = [f(*state) for f in self.maps]
        index = np.concatenate(
            [np.asarray(i, dtype=np.int64) + o for (i, _), o in zip(parts, self.offsets)]
        )
        return index, np.concatenate([np.asarray(v, dtype=float) for _, v in parts])

    def __repr__(self) -> str:
        return "Concat(" + ", ".join(repr(f) for f in self.maps) + ")"


SIDE = 0.5  # m, the raster of Sampled.of: tile edges of 1 m cells and 8 tilings of 4 m lie on it
MAX_FEATURES = 4096  # d of a Sampled map at most
MAX_ACTIVE = 16  # non-zero features of one square at most (the learner's cost grows with it)
MAX_VALUE = 1e3  # |feature| at most


class Sampled:
    """A feature map of a position read off a raster: the features of each square's centre.

    Args:
        table: (ny, nx, d) finite numbers, the features of the centre of square (i, j),
            ``((j + 0.5) side, (i + 0.5) side)``: row i is y, column j is x.
        side: metres, the side of a square (> 0).

    Anywhere in a square (and clipped onto the raster outside it) the map gives that
    square's features, sparse: n_active is the most non-zero features of a square, the
    others padded with value 0 (which moves no weight and counts no visit). Every square
    must have a non-zero feature (the step alpha / (phi . phi) needs one), at most
    :data:`MAX_ACTIVE` of them, d at most :data:`MAX_FEATURES` and every |value| at most
    :data:`MAX_VALUE`. A map whose features are constant on the squares (tile codings whose
    edges lie on the raster: 1 m cells, 4 m tiles in 8 tilings, on the 0.5 m raster) is
    read back exactly.
    """

    def __init__(self, table, side: float = SIDE):
        self.side = check_real("side", side, 0.0, low_open=True)
        try:
            table = np.asarray(table, dtype=float)
        except (TypeError, ValueError):
            raise TypeError(
                f"table must be an (ny, nx, d) array of numbers, got {short_repr(table)}"
            ) from None
        if table.ndim != 3 or 0 in table.shape:
            raise ValueError(
                f"table must be an (ny, nx, d) array with ny, nx, d >= 1, got shape {table.shape}"
            )
        ny, nx, d = table.shape
        if d > MAX_FEATURES:
            raise ValueError(f"table has d = {d} features; at most {MAX_FEATURES} are allowed")
        bad = ~np.isfinite(table) | (np.abs(np.nan_to_num(table)) > MAX_VALUE)
        if bad.any():
            i, j, k = (int(v) for v in np.argwhere(bad)[0])
            raise ValueError(
                f"feature {k} at {self.centre(i, j)} is {float(table[i, j, k])!r}: every feature must "
                f"be finite, |value| <= {MAX_VALUE:g}"
            )
        nonzero = table != 0
        counts = nonzero.sum(axis=2)
        for what, where in (
            ("no non-zero feature", counts == 0),
            (f"more than {MAX_ACTIVE} non-zero features", counts > MAX_ACTIVE),
        ):
            if where.any():
                i, j = (int(v) for v in np.argwhere(where)[0])
                raise ValueError(
                    f"the features at {self.centre(i, j)} have {what} ({int(counts[i, j])}): "
                    f"every position needs 1 to {MAX_ACTIVE}"
                )
        k = int(counts.max())
        order = np.argsort(~nonzero, axis=2, kind="stable")[..., :k]  # non-zero first, in order
        self.index = np.ascontiguousarray(order, dtype=np.int64)
        self.value = np.ascontiguousarray(np.take_along_axis(table, order, axis=2))
        self.ny, self.nx, self.n_features, self.n_active = ny, nx, d, k

    def centre(self, i: int, j: int) -> tuple[float, float]:
        """(x, y) m, the centre of square (row i, column j)."""
        return ((j + 0.5) * self.side, (i + 0.5) * self.side)

    @classmethod
    def of(cls, feature, world, side: float = SIDE) -> Sampled:
        """``feature(x, y) -> (d,)`` numbers sampled at the centres of ``side`` m squares
        covering the world's box (row i, column j: y then x)."""
        side = check_real("side", side, 0.0, low_open=True)
        nx, ny = math.ceil(world.width / side), math.ceil(world.height / side)
        rows = []
        for i in range(ny):
            for j in range(nx):
                out = np.asarray(feature((j + 0.5) * side, (i + 0.5) * side), dtype=float)
                if out.ndim != 1:
                    raise ValueError(
                        f"feature(x, y) must return a 1-D array of numbers, got shape {out.shape} "
                        f"at {((j + 0.5) * side, (i + 0.5) * side)}"
                    )
                rows.append(out)
        if len({len(r) for r in rows}) != 1:
            raise ValueError(
                f"feature(x, y) must return the same number of features everywhere, got "
                f"{sorted({len(r) for r in rows})}"
            )
        return cls(np.array(rows).reshape(ny, nx, -1), side)

    def __call__(self, x: float, y: float):
        """``(index, value)``: the square's features (n_active of them, zeros padding)."""
        x, y = _position(x, y)
        i = min(max(int(y // self.side), 0), self.ny - 1)
        j = min(max(int(x // self.side), 0), self.nx - 1)
        return self.index[i, j], self.value[i, j]

    def __repr__(self) -> str:
        return (
            f"Sampled({self.ny} x {self.nx} squares of {self.side:g} m, {self.n_features} "
            f"features, up to {self.n_active} active)"
        )


def dense(feature_map, *state) -> np.ndarray:
    """The whole (d,) feature vector phi(state) of a sparse ``(index, value)`` map."""
    index, value = feature_map(*state)
    phi = np.zeros(feature_map.n_features)
    np.add.at(phi, np.asarray(index, dtype=np.int64), np.asarray(value, dtype=float))
    return phi


__all__ = ["RBF", "Concat", "OneHot", "Sampled", "TileCoder", "dense", "tile_indices"]

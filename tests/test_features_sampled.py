"""A feature map read off a raster (mqteach.learn.features.Sampled): what notebook 07's
judge trains on, from a student's features sampled in the sandbox."""

from __future__ import annotations

import numpy as np
import pytest

from mqteach.driftworld.approximate import (
    arrivals,
    drift_features,
    raster_features,
    train_approximate,
)
from mqteach.learn.features import MAX_ACTIVE, RBF, Concat, Sampled, TileCoder, dense
from mqteach.model import maps
from mqteach.model.continuous import ContinuousWorld


@pytest.fixture(scope="module")
def world():
    return ContinuousWorld.from_grid(maps.wei_ni_2019())


def test_tile_codings_on_the_raster_are_read_back_exactly(world):
    """1 m cells and 8 tilings of 4 m tiles have every edge on the 0.5 m raster: the
    sampled map gives the map's own features at every position, not only at centres."""
    f = drift_features(world)
    s = Sampled.of(lambda x, y: dense(f, x, y), world)
    assert (s.ny, s.nx, s.n_features, s.n_active) == (40, 40, 729, 9)
    gen = np.random.default_rng(7)
    for x, y in [
        (0.0, 0.0),
        (19.999, 19.999),
        (4.0, 3.5),
        (0.5, 0.5),
        *gen.uniform(0, 20, (300, 2)),
    ]:
        i, v = s(x, y)
        assert np.array_equal(dense(s, x, y), dense(f, x, y)), (x, y)
        assert np.array_equal(np.sort(i), np.sort(f(x, y)[0])) and np.all(v == 1.0)


def test_a_dense_map_keeps_its_centre_values_and_pads_with_zeros():
    table = np.zeros((2, 3, 4))
    table[0, 0] = [0.0, 2.5, 0.0, -1.0]
    table[0, 1] = [1.0, 0.0, 0.0, 0.0]
    table[0, 2] = [0.0, 0.0, 3.0, 0.0]
    table[1] = [0.5, 0.5, 0.5, 0.5]
    s = Sampled(table, side=2.0)
    assert (s.n_features, s.n_active) == (4, 4)
    index, value = s(1.9, 0.1)  # square (0, 0)
    assert index[:2].tolist() == [1, 3] and value.tolist() == [2.5, -1.0, 0.0, 0.0]
    assert np.array_equal(dense(s, 1.9, 0.1), table[0, 0])
    assert np.array_equal(dense(s, 2.0, 0.0), table[0, 1])  # an edge: the square it starts
    assert np.array_equal(dense(s, 99.0, -5.0), table[0, 2])  # clipped onto the raster
    assert np.array_equal(dense(s, 0.0, 3.0), table[1, 0])
    assert s.centre(1, 2) == (5.0, 3.0)


def test_bad_tables_are_refused_with_the_square_named():
    with pytest.raises(
        ValueError, match=r"no non-zero feature \(0\).*\(0.75, 0.25\)|\(0.75, 0.25\).*no non-zero"
    ):
        t = np.ones((1, 2, 3))
        t[0, 1] = 0.0
        Sampled(t)
    with pytest.raises(ValueError, match=f"more than {MAX_ACTIVE} non-zero"):
        Sampled(np.ones((1, 1, MAX_ACTIVE + 1)))
    with pytest.raises(ValueError, match="feature 1 at \\(0.25, 0.25\\) is nan"):
        Sampled(np.array([[[1.0, np.nan]]]))
    with pytest.raises(ValueError, match=r"\|value\| <= 1000"):
        Sampled(np.array([[[1.0, 1e4]]]))
    with pytest.raises(ValueError, match="at most 4096"):
        Sampled(np.ones((1, 1, 4097)) * np.eye(1, 4097))
    with pytest.raises(ValueError, match=r"\(ny, nx, d\).*shape \(2, 2\)"):
        Sampled(np.ones((2, 2)))
    with pytest.raises(ValueError, match="side must be"):
        Sampled(np.ones((1, 1, 1)), side=0.0)
    with pytest.raises(TypeError, match="table must be"):
        Sampled([[["a"]]])


def test_of_refuses_features_of_changing_length_or_shape(world):
    with pytest.raises(ValueError, match=r"same number of features everywhere, got \[1, 2\]"):
        Sampled.of(lambda x, y: np.ones(1 if x < 10 else 2), world)
    with pytest.raises(ValueError, match="1-D array"):
        Sampled.of(lambda x, y: np.ones((2, 2)), world)


def test_rbf_sampled_is_the_rbf_at_each_centre(world):
    rbf = RBF(20.0, 20.0, spacing=5.0)  # 4 x 4 centres, all active: MAX_ACTIVE = 16 of them
    s = Sampled.of(rbf.values, world)
    assert s.n_active == MAX_ACTIVE == 16
    assert np.allclose(dense(s, 7.6, 12.2), rbf.values(7.75, 12.25))
    with pytest.raises(ValueError, match="more than 16 non-zero features"):
        Sampled.of(RBF(20.0, 20.0, spacing=4.0).values, world)  # 25 centres
    assert np.allclose(s.value.sum(axis=2), 1.0)


def test_training_on_the_sampled_tiles_is_training_on_the_tiles(world):
    """The judge of 07's last question trains on the sampled map, and train_approximate on
    the raster of its default features: for tile codings whose edges lie on the raster it
    is the library's learner on the tiles themselves, bit for bit."""
    f = drift_features(world)
    s = Sampled.of(lambda x, y: dense(f, x, y), world)
    a, _ = train_approximate(world, "double-gyre", 2.0, seed=3, episodes=30, features=f)
    b, _ = train_approximate(world, "double-gyre", 2.0, seed=3, episodes=30, features=s)
    c, policy = train_approximate(world, "double-gyre", 2.0, seed=3, episodes=30)
    assert np.array_equal(a.steps, b.steps) and np.array_equal(a.steps, c.steps)
    assert np.array_equal(a.W, b.W) and np.array_equal(a.W, c.W)
    raster = raster_features(world)
    assert isinstance(raster, Sampled) and policy.features is raster
    assert (raster.ny, raster.nx, raster.n_features, raster.n_active) == (40, 40, 729, 9)
    assert raster_features(world) is raster  # built once
    assert not raster.index.flags.writeable  # shared by every run: nobody writes into it


def test_tiles_off_the_raster_are_not_read_off_it(world):
    """3 m tiles in 8 tilings have edges at multiples of 0.375 m: not on the 0.5 m raster,
    so the default features stay the tile coding itself."""
    assert TileCoder(20.0, 20.0, tile=4.0, tilings=8).edges_on(0.5)  # offsets 0.5 k m
    assert not TileCoder(20.0, 20.0, tile=3.0, tilings=8).edges_on(0.5)  # 0.375 k m
    f = raster_features(world, tile=3.0)
    assert isinstance(f, Concat) and f.n_features == 441 + 8 * 8 * 8
    assert isinstance(raster_features(world, tile=2.0, tilings=4), Sampled)  # 0.5 m steps
    assert isinstance(raster_features(world, tile=2.0, tilings=8), Concat)  # 0.25 m steps


def test_arrivals_separates_features_that_tell_places_apart_from_one_that_cannot(world):
    """A constant feature gives every position the same greedy move: it never arrives;
    the library's features arrive (2 m/s, training seed 4, 8 water seeds)."""
    const = Sampled(np.ones((1, 1, 1)), side=20.0)
    assert arrivals(world, const, 2.0, seed=4, water_seeds=range(4)).tolist() == [False] * 4
    good = arrivals(world, drift_features(world), 2.0, seed=4, water_seeds=range(8))
    assert good.dtype == bool and good.shape == (8,) and good.mean() >= 0.75
    again = arrivals(world, drift_features(world), 2.0, seed=4, water_seeds=range(8))
    assert np.array_equal(good, again)


def test_arrivals_bad_input(world):
    with pytest.raises(ValueError, match="at least one seed"):
        arrivals(world, drift_features(world), water_seeds=[])
    with pytest.raises(ValueError, match="water_seeds"):
        arrivals(world, drift_features(world), water_seeds=[-1])

"""SplitMix64: the one random stream of the learning loop, the same bits compiled or not.

One numpy Generator (``seed=``) is the only source of randomness: the learner draws
one 64-bit key from it per run (:func:`key_from`), and every draw of the run comes
from that key by SplitMix64 (Steele, Lea and Flood 2014), a counter-based generator:
the i-th draw is a fixed mixing function of ``key + i * 0x9E3779B97F4A7C15``. Its 53
high bits give a uniform double in [0, 1).

The key is a plain uint64 value passed in and handed back, ``u, key = uniform(key)``:
numba keeps it in a register, and plain Python runs the very same lines on numpy
uint64 scalars, so compiled and uncompiled runs draw the same numbers. Plain Python
warns about the wrap-around that *is* SplitMix64's arithmetic (mod 2**64): callers
that run these lines uncompiled do so under :func:`wrapping`.
"""

from __future__ import annotations

import numpy as np

GOLDEN = np.uint64(0x9E3779B97F4A7C15)  # 2**64 / golden ratio: the counter's step
MIX1 = np.uint64(0xBF58476D1CE4E5B9)
MIX2 = np.uint64(0x94D049BB133111EB)
S11, S27, S30, S31 = np.uint64(11), np.uint64(27), np.uint64(30), np.uint64(31)
TO_UNIT = 1.0 / 9007199254740992.0  # 2**-53


def uniform(key):
    """One U[0, 1) draw and the advanced key: ``u, key = uniform(key)``."""
    key = key + GOLDEN
    z = (key ^ (key >> S30)) * MIX1
    z = (z ^ (z >> S27)) * MIX2
    z = z ^ (z >> S31)
    # z >> 11 < 2**53 fits an int64 exactly, whose conversion to float is the fast one.
    return np.int64(z >> S11) * TO_UNIT, key


def key_from(rng: np.random.Generator) -> np.uint64:
    """The key of a run: one 64-bit draw from the run's Generator."""
    return np.uint64(rng.integers(0, 2**64, dtype=np.uint64))


def wrapping():
    """A context in which plain-Python uint64 wrap-around (mod 2**64) does not warn."""
    return np.errstate(over="ignore")

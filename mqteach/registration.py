"""mqteach's environment in Gymnasium's registry: ``gym.make("mqteach/DriftGrid-v0")``.

This module imports nothing heavy: Gymnasium may call :func:`register_envs` while it
is itself being imported, and :mod:`mqteach.env` (the class, which needs all of
Gymnasium) loads only when an environment is made.

When the id gets registered, by Gymnasium version:

* Gymnasium 0.29 loads the ``gymnasium.envs`` entry point of pyproject.toml at
  ``import gymnasium``: the id exists after ``import gymnasium`` alone.
* Gymnasium 1.0 removed that plugin system (entry points are no longer read). The
  id is then registered by ``import mqteach`` when Gymnasium is already imported,
  by ``import mqteach.env`` in any order, or by ``gym.make`` itself through the
  module prefix: ``gym.make("mqteach:mqteach/DriftGrid-v0")`` imports mqteach first.

The spec holds the step limit (``max_episode_steps``, so ``gym.make`` adds a
:class:`gymnasium.wrappers.TimeLimit`) and builds the env without a limit of its own,
so ``gym.make(ENV_ID, max_episode_steps=n)`` really gives n-step episodes.
"""

from __future__ import annotations

from .config import DEFAULT_MAX_STEPS  # the step limit of training and of the env

ENV_ID = "mqteach/DriftGrid-v0"


def register_envs() -> None:
    """Register :data:`ENV_ID` (once; a second call does nothing)."""
    from gymnasium.envs.registration import register, registry

    if ENV_ID in registry:
        return
    register(
        ENV_ID,
        entry_point="mqteach.env:DriftGridEnv",
        max_episode_steps=DEFAULT_MAX_STEPS,
        # The vector reward is MO-Gymnasium's convention, which the checker warns about.
        disable_env_checker=True,
        # The TimeLimit of the spec cuts episodes; the env adds no second limit.
        kwargs={"max_episode_steps": None},
    )


__all__ = ["DEFAULT_MAX_STEPS", "ENV_ID", "register_envs"]

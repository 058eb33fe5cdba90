"""The agent player's picture: one figure, drawn once, then only its moving parts.

For a GridWorld, three panels: the map with the robot and the trail of the episode
under way; the SOF of the learned values, ``max_a w . Q(s, a)`` per cell as a heat
map with the greedy action's arrow, shown only in the cells whose values have been
updated (they fill in as the agent learns); and the learning curve (steps per
episode). For any other MOMDP the first two panels are one heat map of
``SOF(Q(s, a))`` by state (rows) and action (columns), the current state marked.

Everything static (the map, the ticks, the labels) is a stored background
(:class:`~mqteach.widgets._common.FigureImage`); a redraw blits only the robot, the
trail, the heat map, the arrows and the curve. Text is the costly part of a redraw, so
none of it moves: the titles are fixed (the changing numbers are printed beside the
picture, in HTML), the curve's axes have fixed limits (log y from 1 to the step cap; x
doubling when the episodes outgrow it) and the colour limits are rounded out to 1, 2
or 5 times a power of ten; the background is drawn again only when one of those changes.
"""

from __future__ import annotations

import numpy as np

from .. import plotting
from ._common import FigureImage, find

ROBOT_COLOR = "#ff7f0e"
TRAIL = 40  # states of the episode under way shown as the trail
FIRST_EPISODES = 20  # the curve's first x range; doubled as needed
TITLE = "max_a SOF(Q(s, a)) and greedy action, where updated"
TABLE = "SOF(Q(s, a)); the robot's state marked"


def nice_limits(values) -> tuple[float, float]:
    """Colour limits holding ``values``, rounded out to 1, 2 or 5 times a power of ten
    (so that they, and the colour bar's ticks, change only now and then)."""
    if len(values) == 0:
        return (-1.0, 0.0)
    lo, hi = float(np.min(values)), float(np.max(values))

    def out(x: float) -> float:  # the smallest nice number >= x > 0
        power = 10.0 ** np.floor(np.log10(x))
        return float(next(m * power for m in (1, 2, 5, 10) if m * power >= x * (1 - 1e-12)))

    low = -out(-lo) if lo < 0 else 0.0
    high = out(hi) if hi > 0 else 0.0
    if high == low:
        low = -1.0 if high == 0 else low - 1.0
    return (low, high)


class PlayerFigure:
    """The picture of an :class:`~mqteach.widgets.AgentPlayer` (see the module docstring)."""

    def __init__(self, mdp, grid, max_steps: int, optimal_steps: float, dpi: int = 72):
        self.mdp, self.grid = mdp, grid
        self.optimal_steps = optimal_steps
        self.max_steps = max(int(max_steps), 2)
        width = 13.0 if grid is not None else 10.0
        self.plot = FigureImage(figsize=(width, 4.3), dpi=dpi)
        fig = self.plot.figure
        # Fixed margins, not the constrained layout: its solver and the extra draw it needs
        # were half the time the player took to appear (the panels' text never changes).
        fig.set_layout_engine("none")
        margins = {"left": 0.045, "right": 0.985, "bottom": 0.12, "top": 0.92, "wspace": 0.3}
        if grid is not None:
            ratios = [1, 1.25, 1.25]
            self.ax_map, self.ax_values, self.ax_curve = fig.subplots(
                1, 3, gridspec_kw={"width_ratios": ratios, **margins}
            )
            self._build_grid()
        else:
            self.ax_map = None
            self.ax_values, self.ax_curve = fig.subplots(
                1, 2, gridspec_kw={"width_ratios": [1, 1], **margins, "left": 0.07}
            )
            self._build_table()
        self._build_curve()
        titles = ("the robot (this episode's trail)", TITLE, "steps per episode")
        for ax, title in zip((self.ax_map, self.ax_values, self.ax_curve), titles, strict=True):
            if ax is not None:
                ax.set_title(title if ax is not self.ax_values or self.grid else TABLE, fontsize=9)
        self.plot.freeze(self._dynamic())

    # --------------------------------------------------------------- building
    def _build_grid(self) -> None:
        grid = self.grid
        plotting.plot_map(grid, ax=self.ax_map)
        (self.trail,) = self.ax_map.plot(
            [], [], color=ROBOT_COLOR, lw=1.5, alpha=0.7, zorder=6, gid="trail"
        )
        (self.robot,) = self.ax_map.plot(
            [], [], "o", color=ROBOT_COLOR, ms=9, mec="black", mew=0.8, zorder=7, gid="robot"
        )
        plotting.plot_map(grid, ax=self.ax_values, drift=False)
        from matplotlib import colormaps

        cmap = colormaps["viridis"].with_extremes(bad=(0, 0, 0, 0))  # unlearned: the map shows
        H, W = grid.shape
        self.heat = self.ax_values.imshow(
            np.full(grid.shape, np.nan), extent=(0, W, H, 0), interpolation="nearest",
            cmap=cmap, vmin=-1.0, vmax=0.0, zorder=1, gid="sof",
        )  # fmt: skip
        self.colorbar = self.plot.figure.colorbar(
            self.heat, ax=self.ax_values, shrink=0.8, label="SOF"
        )
        plotting.plot_policy(grid, np.zeros(grid.n_states, dtype=np.int64), ax=self.ax_values)
        self.arrows = find(self.ax_values, "policy")
        self._arrow_states = plotting.policy_arrows(grid, np.zeros(grid.n_states, np.int64))[0]
        from matplotlib.patches import Rectangle

        self.mark = Rectangle((0, 0), 1, 1, fill=False, ec=ROBOT_COLOR, lw=2, zorder=6)
        self.ax_values.add_patch(self.mark)

    def _build_table(self) -> None:
        S, A = self.mdp.n_states, self.mdp.n_actions
        self.heat = self.ax_values.imshow(
            np.zeros((S, A)), aspect="auto", interpolation="nearest", cmap="viridis",
            vmin=-1.0, vmax=0.0, extent=(-0.5, A - 0.5, S - 0.5, -0.5), gid="sof",
        )  # fmt: skip
        self.colorbar = self.plot.figure.colorbar(
            self.heat, ax=self.ax_values, shrink=0.8, label="SOF(Q(s, a))"
        )
        self.ax_values.set_xlabel("action a")
        self.ax_values.set_ylabel("state s")
        self.ax_values.set_xticks(range(A))
        from matplotlib.patches import Rectangle

        self.mark = Rectangle((0, 0), 1, 1, fill=False, ec=ROBOT_COLOR, lw=2, zorder=6)
        self.ax_values.add_patch(self.mark)
        (self.robot,) = self.ax_values.plot(
            [], [], ">", color=ROBOT_COLOR, ms=9, mec="black", clip_on=False, zorder=7
        )
        self.trail = self.arrows = None

    def _build_curve(self) -> None:
        ax = self.ax_curve
        color = plotting.color_of("learned")
        (self.curve,) = ax.plot([], [], ".-", color=color, lw=1.2, ms=3, gid="curve")
        (self.current,) = ax.plot([], [], "o", mfc="none", mec=color, ms=5, gid="under-way")
        if np.isfinite(self.optimal_steps):
            ax.axhline(
                self.optimal_steps, color=plotting.STRATEGY_COLORS["optimal"], ls="--", lw=1.0,
                label=f"optimal policy ({self.optimal_steps:.3g} expected)", gid="optimal",
            )  # fmt: skip
            ax.legend(fontsize=7, loc="upper right")
        ax.set_yscale("log")
        ax.set_ylim(0.8, 1.5 * self.max_steps)
        ax.set_xlim(0, FIRST_EPISODES)
        ax.set_xlabel("episode")
        ax.set_ylabel("steps per episode")

    def _dynamic(self) -> list:
        parts = [self.robot, self.heat, self.mark, self.curve, self.current]
        parts += [a for a in (self.trail, self.arrows) if a is not None]
        return parts

    # ---------------------------------------------------------------- drawing
    def draw(self, V, learned, state, trail, last, steps, t) -> None:
        """Redraw the moving parts: ``V`` (S, A) SOF(Q); ``learned`` (S,) the states whose
        values changed; ``state`` the robot's state (None before any step); ``trail`` the
        episode's states so far; ``last`` the last (s, a) updated or None; ``steps`` the
        finished episodes' lengths, ``t`` the steps of the one under way (0: none)."""
        best = V.max(axis=1)
        shown = (V if self.grid is None else best[learned]).ravel()
        limits = nice_limits(shown)
        if limits != self.heat.get_clim():  # the colour bar's ticks change: a new background
            self.heat.set_clim(*limits)
            self.plot.freeze(self._dynamic())
        if self.grid is not None:
            self._draw_grid(V, best, learned, state, trail, last)
        else:
            self._draw_table(V, state, last)
        self._draw_curve(steps, t)
        self.plot.blit()

    def _draw_grid(self, V, best, learned, state, trail, last) -> None:
        grid = self.grid
        self.heat.set_data(plotting.values_image(grid, np.where(learned, best, np.nan)))
        policy = V.argmax(axis=1)
        _, _, uv = plotting.policy_arrows(grid, policy)
        self.arrows.set_UVC(uv[:, 0], uv[:, 1])
        states = self._arrow_states
        colors = np.zeros((len(states), 4))  # black arrows, white on the dark end of the map
        colors[:, :3] = (self.heat.norm(best[states]) < 0.45)[:, None]
        colors[:, 3] = np.where(learned[states], 0.9, 0.0)  # none where nothing was updated
        self.arrows.set_facecolor(colors)
        xy = plotting.path_xy(grid, np.asarray(trail[-TRAIL:], dtype=np.int64))
        self.trail.set_data(xy[:, 0], xy[:, 1]) if len(xy) else self.trail.set_data([], [])
        here = (
            plotting.path_xy(grid, np.array([state], dtype=np.int64)) if state is not None else []
        )
        self.robot.set_data(*(([here[0][0]], [here[0][1]]) if len(here) else ([], [])))
        if last is not None:
            r, c = grid.cells[last[0]]
            self.mark.set_xy((c, r))
        self.mark.set_visible(last is not None)

    def _draw_table(self, V, state, last) -> None:
        self.heat.set_data(V)
        if last is not None:
            self.mark.set_xy((last[1] - 0.5, last[0] - 0.5))
        self.mark.set_visible(last is not None)
        self.robot.set_data(*(([-0.5], [state]) if state is not None else ([], [])))

    def _draw_curve(self, steps, t) -> None:
        n = len(steps)
        self.curve.set_data(np.arange(1, n + 1), steps)
        self.current.set_data(([n + 1], [t]) if t else ([], []))
        right = self.ax_curve.get_xlim()[1]
        if n + 1 > right:  # the episodes outgrew the axis: double it and store a new background
            while n + 1 > right:
                right *= 2
            self.ax_curve.set_xlim(0, right)
            self.plot.freeze(self._dynamic())

    def reset_curve(self) -> None:
        """Back to the first x range (after a reset)."""
        if self.ax_curve.get_xlim()[1] != FIRST_EPISODES:
            self.ax_curve.set_xlim(0, FIRST_EPISODES)
            self.plot.freeze(self._dynamic())

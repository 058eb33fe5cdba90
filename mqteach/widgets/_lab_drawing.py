"""The exploration lab's figure: learning curves, the greedy policy, the paths.

A mixin of :class:`mqteach.widgets.lab.ExplorationLab` (which owns the training):
the two map panels keep their map, grid and ticks as a stored background; only
the arrows, the red marks, the paths, the legend, the titles and the whole
learning-curve panel are drawn again on each retrain (see
:class:`~mqteach.widgets._common.FigureImage`).
"""

from __future__ import annotations

import numpy as np

from .. import plotting
from ._common import FigureImage, find


class LabDrawing:
    """Needs ``self.grid`` and ``self.strategy`` (the dropdown) from the lab."""

    def _make_figure(self, dpi: int) -> None:
        self.plot = FigureImage(figsize=(13.0, 4.2), dpi=dpi)
        fig = self.plot.figure
        self._ax_curve, self._ax_policy, self._ax_path = fig.subplots(
            1, 3, gridspec_kw={"width_ratios": [1.5, 1, 1]}
        )
        self._ax_explore = self._ax_curve.twinx()
        self._map_artists = None

    def _clear_curves(self) -> None:
        self._ax_curve.clear()
        self._ax_explore.clear()
        # Clearing resets what twinx set up: a transparent patch, ticks on the right.
        twin = self._ax_explore
        twin.patch.set_visible(False)
        twin.yaxis.tick_right()
        twin.yaxis.set_label_position("right")
        twin.xaxis.set_visible(False)

    def _build_maps(self, optimal, opt_path) -> None:
        grid = self.grid
        start = np.array([grid.state_of[grid.start]])
        plotting.plot_map(grid, ax=self._ax_policy, drift=False)
        plotting.plot_policy(
            grid,
            np.zeros(grid.n_states, dtype=np.int64),
            ax=self._ax_policy,
            optimal=optimal.optimal_actions,
        )
        self._arrows = find(self._ax_policy, "policy")
        self._marks = find(self._ax_policy, "policy-wrong")
        plotting.plot_map(grid, ax=self._ax_path)
        plotting.plot_paths(grid, {"learned": start, "optimal": opt_path}, ax=self._ax_path)
        self._lines = [find(self._ax_path, "path:learned"), find(self._ax_path, "path:optimal")]
        self._ends = [a for a in self._ax_path.lines if a.get_gid() is None][-2:]
        self._ax_path.set_title("most likely paths", fontsize=9)
        self._ax_policy.set_title("a title of typical height", fontsize=9)
        self._ax_curve.set_title("a title of typical height", fontsize=9)
        self._ax_curve.set_xlabel("episode")
        self._ax_curve.set_ylabel("steps per episode")
        self._ax_explore.set_ylabel("tau")
        self.plot.figure.get_layout_engine().set(w_pad=0.08, wspace=0.05)
        self.plot.layout_once()
        self._legend = self._ax_path.get_legend()
        self.plot.freeze(self._dynamic_artists())
        self._map_artists = lambda: [self._arrows, self._marks, *self._lines, *self._ends]

    def _dynamic_artists(self):
        return [
            self._ax_curve,
            self._ax_explore,
            self._arrows,
            self._marks,
            self._ax_policy.title,
            *self._lines,
            *self._ends,
            self._legend,
        ]

    def _draw(self, results, steps, optimal, opt_steps, opt_path, path) -> None:
        if self._map_artists is None:
            self._build_maps(optimal, opt_path)
        self._draw_curves(results, steps, opt_steps)
        self._draw_policy(results[0].policy, optimal)
        self._draw_paths({self.strategy.value: path, "optimal": opt_path})
        for a in self._map_artists():
            a.set_visible(True)
        self.plot.set_dynamic(self._dynamic_artists())
        self.plot.blit()

    def _draw_curves(self, results, steps, opt_steps) -> None:
        name = self.strategy.value
        self._clear_curves()
        self._ax_curve.set_axis_on()
        plotting.plot_learning_curves(
            {name: steps}, ax=self._ax_curve, optimal=opt_steps if np.isfinite(opt_steps) else None
        )
        self._ax_curve.set_yscale("log")
        explore = results[0].exploration
        twin = self._ax_explore
        twin.set_axis_on()
        if np.isfinite(explore).any():
            param = "tau" if name == "softmax" else "epsilon"
            twin.plot(np.arange(1, len(explore) + 1), explore, ":", color="#555555", label=param)
            twin.set_ylabel(param, color="#555555")
            if name == "softmax":
                twin.set_yscale("log")
            else:
                twin.set_ylim(0.0, max(1.1 * float(np.nanmax(explore)), 1e-3))
        else:
            twin.set_yticks([])
        self._ax_curve.set_title(f"{name}: steps per episode", fontsize=9)

    def _draw_policy(self, policy, optimal) -> None:
        """Arrows along run 1's greedy actions, red where not optimal."""
        grid = self.grid
        states, _, uv = plotting.policy_arrows(grid, policy)
        wrong = plotting.wrong_states(grid, policy, optimal.optimal_actions)
        self._arrows.set_UVC(uv[:, 0], uv[:, 1])
        self._arrows.set_facecolor(
            np.where(wrong[states], plotting.WRONG_COLOR, plotting.ARROW_COLOR).tolist()
        )
        self._marks.set_verts(plotting.cell_squares(grid, np.flatnonzero(wrong)))
        self._ax_policy.set_title(
            f"greedy policy of run 1: {int(wrong.sum())} of {len(states)} cells not optimal (red)",
            fontsize=9,
        )

    def _draw_paths(self, paths: dict) -> None:
        """The learned and the optimal most likely paths, and a new legend."""
        colors = plotting.colors_for(paths)
        for i, ((label, path), line, end) in enumerate(
            zip(paths.items(), self._lines, self._ends, strict=True)
        ):
            xy = plotting.path_xy(self.grid, path) + plotting.path_shift(i, len(paths))
            line.set_data(xy[:, 0], xy[:, 1])
            end.set_data([xy[-1, 0]], [xy[-1, 1]])
            line.set_color(colors[label])
            end.set_color(colors[label])
            line.set_label(f"{label} ({len(xy) - 1} steps)")
            line.set_gid(f"path:{label}")
        self._legend.remove()
        self._legend = self._ax_path.legend(
            handles=self._lines, loc="upper right", fontsize=7, framealpha=0.85
        )

    def _draw_failure(self, name: str) -> None:
        """No result: the curve panel says so, the map panels are emptied."""
        self._clear_curves()
        self._ax_explore.set_axis_off()
        self._ax_curve.set_axis_off()
        self._ax_curve.text(
            0.5,
            0.5,
            f"{name}: no result\n(see the message)",
            ha="center",
            va="center",
            transform=self._ax_curve.transAxes,
        )
        if self._map_artists is not None:
            for a in self._map_artists():
                a.set_visible(False)
            self._legend.set_visible(False)
            self._ax_policy.set_title("", fontsize=9)
        self.plot.blit()

"""The exploration lab: choose a selection strategy and its parameters, retrain
MQ-Learning (:func:`mqteach.learner.train`) and compare with the exact optimum.

Every change retrains (debounced) and redraws three panels: the steps per
episode (mean and band over runs, with the exploration parameter epsilon or tau
on a second axis and the optimal policy's expected steps as a dashed line), the
final greedy policy of the first run with the cells where it is not optimal in
red, and its most likely path beside the optimal one.
"""

from __future__ import annotations

import numpy as np

from .. import plotting
from ..dp import DEFAULT_GAMMA, policy_evaluation, value_iteration
from ..gridworld import GridWorld
from ..paths import most_likely_path
from ._common import (
    Debouncer,
    FigureImage,
    LiveWidget,
    find,
    grid_or_default,
    message_html,
    number_html,
    shown,
)

LAB_STRATEGIES = ("epsilon-greedy", "adaptive-epsilon", "softmax", "roulette", "greedy")
# (epsilon, epsilon decay, tau, tau decay) set when a strategy is chosen: the
# defaults of mqteach.strategies (a decay of 1 means a fixed parameter).
PRESETS = {
    "epsilon-greedy": {"epsilon": 0.1, "epsilon_decay": 1.0},
    "adaptive-epsilon": {"epsilon": 1.0, "epsilon_decay": 0.99},
    "softmax": {"tau": 1.0, "tau_decay": 0.99},
    "roulette": {},
    "greedy": {},
}
EPSILON_FLOOR = 0.001  # the floors of mqteach.strategies' default schedules
TAU_FLOOR = 0.005
TAU_MIN = 1e-3
LAST = 100  # the readout's "last episodes" window


def make_lab_strategy(
    name: str, epsilon: float, epsilon_decay: float, tau: float, tau_decay: float
):
    """The strategy object for the lab's controls: a decay rate of 1 keeps the
    parameter fixed, a rate below 1 multiplies it by the rate every episode down
    to the default floor (or to the start value, when that is lower)."""
    from ..schedules import Constant, ExponentialDecay
    from ..strategies import EpsilonGreedy, Softmax, make_strategy

    def schedule(start, rate, floor):
        if rate >= 1.0:
            return Constant(start)
        return ExponentialDecay(start=start, floor=min(floor, start), rate=rate)

    if name in ("epsilon-greedy", "adaptive-epsilon"):
        return EpsilonGreedy(schedule(epsilon, epsilon_decay, EPSILON_FLOOR), name=name)
    if name == "softmax":
        return Softmax(schedule(tau, tau_decay, TAU_FLOOR))
    return make_strategy(name)


class ExplorationLab(LiveWidget):
    """Sliders for MQ-Learning's exploration, retraining live.

    Args:
        grid: the map (default :func:`mqteach.maps.wei_ni_2019`).
        weights: the SOF weights (path, safety).
        strategy: the initial strategy (one of :data:`LAB_STRATEGIES`).
        episodes, runs, seed: the initial training budget and seed; run i uses
            the i-th seed spawned from ``seed``, as in :func:`mqteach.experiment.run_experiment`.
        debounce: seconds of quiet before retraining.

    Attributes (each waits for a pending retrain): :attr:`results` (one
    :class:`~mqteach.learner.TrainResult` per run, or None after a failure),
    :attr:`mean_steps_last` (mean steps of the last 100 episodes over runs),
    :attr:`agreement` (share of reachable cells where run 0's greedy policy is
    optimal), :attr:`learned_sof` and :attr:`optimal_sof` (the exact SOF value at
    the start of run 0's greedy policy and of the optimal one),
    :attr:`optimal_steps`, :attr:`path`, :attr:`error` (the last failure's text).
    """

    def __init__(
        self,
        grid: GridWorld | None = None,
        weights=(0.5, 0.5),
        strategy: str = "softmax",
        episodes: int = 1000,
        runs: int = 1,
        seed: int = 0,
        debounce: float = 0.05,
        dpi: int = 80,
    ):
        import ipywidgets as widgets

        from ..sof import normalise_weights

        grid = grid_or_default(grid)
        if strategy not in LAB_STRATEGIES:
            raise ValueError(f"strategy must be one of {LAB_STRATEGIES}, got {strategy!r}")
        self.grid = grid
        self.mdp = grid.to_mdp()
        self.weights = normalise_weights(weights, self.mdp.n_objectives)
        self._optimal_cache: dict[float, tuple] = {}
        style = {"description_width": "110px"}

        def slider(cls, **kw):
            layout = widgets.Layout(width="360px")  # one each: display is toggled per slider
            return cls(continuous_update=False, style=style, layout=layout, **kw)

        self.strategy = widgets.Dropdown(
            options=LAB_STRATEGIES, value=strategy, description="strategy", style=style
        )
        self.epsilon = slider(
            widgets.FloatSlider, value=0.1, min=0.0, max=1.0, step=0.01, description="epsilon"
        )
        self.epsilon_decay = slider(
            widgets.FloatSlider,
            value=1.0,
            min=0.9,
            max=1.0,
            step=0.001,
            readout_format=".3f",
            description="epsilon decay",
        )
        self.tau = slider(
            widgets.FloatLogSlider,
            value=1.0,
            base=10,
            min=np.log10(TAU_MIN),
            max=1.0,
            step=0.1,
            readout_format=".3g",
            description="tau",
        )
        self.tau_decay = slider(
            widgets.FloatSlider,
            value=0.99,
            min=0.9,
            max=1.0,
            step=0.001,
            readout_format=".3f",
            description="tau decay",
        )
        self.alpha = slider(
            widgets.FloatSlider, value=0.5, min=0.01, max=1.0, step=0.01, description="alpha"
        )
        self.gamma = slider(
            widgets.FloatSlider,
            value=DEFAULT_GAMMA,
            min=0.5,
            max=0.99,
            step=0.01,
            description="gamma",
        )
        self.episodes = slider(
            widgets.IntSlider, value=episodes, min=50, max=3000, step=50, description="episodes"
        )
        self.runs = slider(widgets.IntSlider, value=runs, min=1, max=10, description="runs")
        self.seed = widgets.BoundedIntText(
            value=seed, min=0, max=2**31 - 1, description="seed", style=style
        )
        self.retrain_button = widgets.Button(description="retrain", icon="refresh")
        self._make_readouts()
        self.plot = FigureImage(figsize=(13.0, 4.2), dpi=dpi)
        fig = self.plot.figure
        self._ax_curve, self._ax_policy, self._ax_path = fig.subplots(
            1, 3, gridspec_kw={"width_ratios": [1.5, 1, 1]}
        )
        self._ax_explore = self._ax_curve.twinx()
        self._holding = False
        self._debouncer = Debouncer(self._retrain, delay=debounce)
        controls = [self.epsilon, self.epsilon_decay, self.tau, self.tau_decay, self.alpha]
        controls += [self.gamma, self.episodes, self.runs, self.seed]
        for w in controls:
            w.observe(self._changed, "value")
        self.strategy.observe(self._strategy_changed, "value")
        self.retrain_button.on_click(lambda _b: self._debouncer.request())
        left = widgets.VBox([self.strategy, self.epsilon, self.epsilon_decay, self.tau])
        right = widgets.VBox([self.tau_decay, self.alpha, self.gamma, self.episodes])
        extra = widgets.VBox([self.runs, self.seed, self.retrain_button])
        self.widget = widgets.VBox(
            [
                widgets.HBox([left, right, extra]),
                widgets.HBox([self.value_label, self.readout]),
                self.message,
                self.plot.widget,
            ]
        )
        self.widget.add_class("mqteach-exploration-lab")
        self._apply_preset(strategy)
        self._map_artists = None
        self._debouncer.run_now()

    # --------------------------------------------------------------- readouts
    results = shown("_results")
    mean_steps_last = shown("_mean_steps_last")
    agreement = shown("_agreement")
    learned_sof = shown("_learned_sof")
    optimal_sof = shown("_optimal_sof")
    optimal_steps = shown("_optimal_steps")
    path = shown("_path")
    error = shown("_error")

    def settings(self) -> dict:
        """The training arguments the controls describe now (what :meth:`_retrain` runs)."""
        return {
            "strategy": make_lab_strategy(
                self.strategy.value,
                float(self.epsilon.value),
                float(self.epsilon_decay.value),
                float(self.tau.value),
                float(self.tau_decay.value),
            ),
            "episodes": int(self.episodes.value),
            "alpha": float(self.alpha.value),
            "gamma": float(self.gamma.value),
            "weights": self.weights,
        }

    def seeds(self) -> list[int]:
        """The per-run seeds, derived as :func:`mqteach.experiment.run_experiment` does
        (run i here is run i there, for the same root seed)."""
        from ..experiment import run_seeds

        return list(run_seeds(int(self.seed.value), int(self.runs.value)))

    # --------------------------------------------------------------- controls
    def _apply_preset(self, name: str) -> None:
        self._holding = True
        try:
            for key, value in PRESETS[name].items():
                getattr(self, key).value = value
        finally:
            self._holding = False
        uses_eps = name in ("epsilon-greedy", "adaptive-epsilon")
        for w in (self.epsilon, self.epsilon_decay):
            w.layout.display = None if uses_eps else "none"
        for w in (self.tau, self.tau_decay):
            w.layout.display = None if name == "softmax" else "none"

    def _strategy_changed(self, change) -> None:
        self._apply_preset(change["new"])
        self._debouncer.request()

    def _changed(self, change) -> None:
        if not self._holding:
            self._debouncer.request()

    # --------------------------------------------------------------- training
    def _optimal(self, gamma: float):
        """The DP reference for this gamma (cached): solution, expected steps, path."""
        from ..experiment import expected_steps

        if gamma not in self._optimal_cache:
            sol = value_iteration(self.mdp, self.weights, gamma)
            steps = expected_steps(self.mdp, sol.policy)
            self._optimal_cache[gamma] = (sol, steps, most_likely_path(self.mdp, sol.policy))
        return self._optimal_cache[gamma]

    def _retrain(self) -> None:
        from ..experiment import policy_agreement
        from ..learner import train

        self._results = None
        # Sent at once (the comm does not wait for the kernel to be idle): a long
        # retrain shows that it is running.
        self.message.value = message_html("training …")
        try:
            args = self.settings()
            optimal, opt_steps, opt_path = self._optimal(args["gamma"])
            results = [train(self.mdp, seed=s, **args) for s in self.seeds()]
        except Exception as err:  # never crash the kernel from a slider: say why
            self._fail(err)
            return
        self._error = ""
        mdp = self.mdp
        first = results[0]
        cells = self.grid.reachable & ~mdp.terminal
        self._agreement = policy_agreement(first.greedy_actions(), optimal.optimal_actions, cells)
        steps = np.array([r.steps for r in results])
        self._mean_steps_last = float(steps[:, -LAST:].mean())
        self._optimal_steps = float(opt_steps)
        w = self.weights
        learned_v = mdp.start_distribution @ policy_evaluation(mdp, first.policy, args["gamma"])
        self._learned_sof = float(w @ learned_v)
        self._optimal_sof = float(w @ optimal.start_value(mdp))
        self._path = most_likely_path(mdp, first.policy)
        self._results = results
        reaches = bool(mdp.terminal[self._path[-1]])
        self._draw(results, steps, optimal, opt_steps, opt_path)
        self.value_label.value = number_html(
            f"mean steps, last {min(LAST, steps.shape[1])} episodes", self._mean_steps_last, ".2f"
        )
        self.readout.value = (
            f"&nbsp;&nbsp;optimal expected steps {opt_steps:.2f}; greedy policy optimal in "
            f"{100 * self._agreement:.1f}% of reachable cells; SOF at start: learned "
            f"{self._learned_sof:.3f}, optimal {self._optimal_sof:.3f}; collisions in the "
            f"last episode {int(first.collisions[-1])}"
        )
        self.message.value = (
            ""
            if reaches
            else message_html(
                "The learned greedy policy's most likely path does not reach the goal "
                "(too little training or exploration): try more episodes or more exploration.",
                "warning",
            )
        )

    def _fail(self, err: Exception) -> None:
        self._error = f"{type(err).__name__}: {err}"
        name = self.strategy.value
        hint = (
            " Fitness-proportionate selection needs fitness >= 0, but every reward here is "
            "a cost, so SOF(Q) turns negative after the first update: the reason the paper "
            "moves on to the Boltzmann (softmax) rule."
            if name == "roulette"
            else ""
        )
        self.message.value = message_html(f"{name} could not train: {err}.{hint}", "error")
        self.value_label.value = ""
        self.readout.value = ""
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

    def _clear_curves(self) -> None:
        self._ax_curve.clear()
        self._ax_explore.clear()
        # Clearing resets what twinx set up: a transparent patch, ticks on the right.
        twin = self._ax_explore
        twin.patch.set_visible(False)
        twin.yaxis.tick_right()
        twin.yaxis.set_label_position("right")
        twin.xaxis.set_visible(False)

    # The two map panels keep their map, grid and ticks as a stored background;
    # only the arrows, the red marks, the paths, the legend, the titles and the
    # whole learning-curve panel are drawn again on each retrain.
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

    def _draw(self, results, steps, optimal, opt_steps, opt_path) -> None:
        grid, name = self.grid, self.strategy.value
        if self._map_artists is None:
            self._build_maps(optimal, opt_path)
        self._clear_curves()
        self._ax_curve.set_axis_on()
        plotting.plot_learning_curves(
            {name: steps}, ax=self._ax_curve, optimal=opt_steps if np.isfinite(opt_steps) else None
        )
        self._ax_curve.set_yscale("log")
        explore = results[0].exploration
        self._ax_explore.set_axis_on()
        if np.isfinite(explore).any():
            param = "tau" if name == "softmax" else "epsilon"
            self._ax_explore.plot(
                np.arange(1, len(explore) + 1), explore, ":", color="#555555", label=param
            )
            self._ax_explore.set_ylabel(param, color="#555555")
            if name == "softmax":
                self._ax_explore.set_yscale("log")
            else:
                self._ax_explore.set_ylim(0.0, max(1.1 * float(np.nanmax(explore)), 1e-3))
        else:
            self._ax_explore.set_yticks([])
        self._ax_curve.set_title(f"{name}: steps per episode", fontsize=9)
        # The policy panel: arrows along run 1's greedy actions, red where not optimal.
        policy = results[0].policy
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
        # The path panel: the learned and the optimal most likely paths, a new legend.
        paths = {name: self._path, "optimal": opt_path}
        colors = plotting.colors_for(paths)
        for i, ((label, path), line, end) in enumerate(
            zip(paths.items(), self._lines, self._ends, strict=True)
        ):
            xy = plotting.path_xy(grid, path) + plotting.path_shift(i, len(paths))
            line.set_data(xy[:, 0], xy[:, 1])
            end.set_data([xy[-1, 0]], [xy[-1, 1]])
            line.set_color(colors[label])
            end.set_color(colors[label])
            line.set_label(f"{label} ({len(xy) - 1} steps)")
            line.set_gid(f"path:{label}")
        for a in self._map_artists():
            a.set_visible(True)
        self._legend.remove()
        self._legend = self._ax_path.legend(
            handles=self._lines, loc="upper right", fontsize=7, framealpha=0.85
        )
        self.plot.set_dynamic(self._dynamic_artists())
        self.plot.blit()

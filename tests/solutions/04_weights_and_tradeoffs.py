"""Solutions of notebook 04's exercises: the code that replaces each answer cell."""

SOLUTIONS = {
    "shortest_value": ("answer = value_iteration(mdp, (1.0, 0.0), 0.99).start_value(mdp)[0]"),
    "switch_weight": "answer = mqteach.pareto_front(mdp, 0.99).weight_intervals()[-1, 1]",
    "blocked_sof": (
        "blocked = grid.with_cell((5, 19), '#').to_mdp()\n"
        "sol = value_iteration(blocked, (0.5, 0.5), GAMMA)\n"
        "answer = sol.weights @ sol.start_value(blocked)"
    ),
    "danger_steps": (
        "risky = grid.with_cell((2, 18), '3').to_mdp()\n"
        "answer = len(most_likely_path(risky, value_iteration(risky, (0.5, 0.5), GAMMA).policy)) - 1"
    ),
}

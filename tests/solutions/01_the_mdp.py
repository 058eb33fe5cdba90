SOLUTIONS = {
    "n_unsafe": "answer = int((grid.danger > 0).sum())",
    "drift_outcome": "answer = mdp.P[grid.state_of[10, 11], 1, grid.state_of[9, 12]]",
    "penalty": "answer = grid.penalty[6, 15]",
    "king_steps": (
        "king = maps.windy_gridworld(actions=8).to_mdp()\n"
        "answer = len(most_likely_path(king, value_iteration(king, [1, 0], 0.99).policy)) - 1"
    ),
    "careful_value": "answer = value_iteration(mdp, [0.5, 0.5], gamma=0.99).start_value(mdp)",
}

SOLUTIONS = {
    "optimal_steps": "answer = expected_steps(mdp, value_iteration(mdp, (0.5, 0.5)).policy)",
    "adaptive_last200": 'answer = ex.curves["adaptive-epsilon"][:, -200:].mean()',
    "softmax_share": (
        'answer = next(s.optimal_share for s in ex.summary() if s.strategy == "softmax")'
    ),
    "still_water_steps": (
        "still = maps.wei_ni_2019(drift_prob=0.0).to_mdp()\n"
        "answer = expected_steps(still, value_iteration(still, (0.5, 0.5)).policy)"
    ),
}

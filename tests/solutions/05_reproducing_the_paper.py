SOLUTIONS = {
    "optimal_steps": "answer = expected_steps(mdp, value_iteration(mdp, (0.9, 0.1)).policy)",
    "adaptive_last100": 'answer = ex.curves["adaptive-epsilon"][:, -100:].mean()',
    "softmax_share": (
        "from mqteach.experiment import policy_agreement\n"
        "answer = max(\n"
        "    policy_agreement(r.greedy_actions(), optimal.optimal_actions, ex.cells)\n"
        '    for r in ex.results["softmax"]\n'
        ")"
    ),
    "still_water_steps": (
        "still = maps.wei_ni_2019(drift_prob=0.0).to_mdp()\n"
        "answer = expected_steps(still, value_iteration(still, (0.5, 0.5)).policy)"
    ),
}

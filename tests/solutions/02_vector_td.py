SOLUTIONS = {
    "sof_value": "answer = sof([-3.0, -1.0], (0.25, 0.75))",
    "a_star": "answer = int(np.argmax(sof(Q_NEXT, WEIGHTS)))",
    "td_delta": "answer = REWARD + GAMMA * Q_NEXT[int(np.argmax(sof(Q_NEXT, WEIGHTS)))] - Q_SA",
    "terminal_update": "answer = Q_SA + ALPHA * (REWARD - Q_SA)",
    "windy_steps": (
        "windy = maps.windy_gridworld(actions=4).to_mdp()\n"
        "res = train(windy, weights=(1, 0), strategy=EpsilonGreedy(0.1), episodes=300, gamma=1.0, seed=0)\n"
        "answer = expected_steps(windy, res.policy)"
    ),
}

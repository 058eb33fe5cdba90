SOLUTIONS = {
    "eps_probs": "answer = epsilon_greedy_probs(q_ex, (0.5, 0.5), 0.2)",
    "softmax_probs": "answer = softmax_probs(q_ex, (0.5, 0.5), 0.5)",
    "scale_invariant": 'answer = ["greedy", "epsilon-greedy", "roulette"]',
    "floor_episode": (
        "v = ExponentialDecay(1.0, 0.01, 0.98).values(1000)\n"
        "answer = int(np.flatnonzero(v == 0.01)[0])"
    ),
}

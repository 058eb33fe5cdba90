SOLUTIONS = {
    "top_speed": "answer = Robot(max_thrust=3.0, drag=1.5).top_speed",
    "upstream_speed": "answer = Robot().top_speed - 0.4",
    "drift_prob": "answer = 0.45 / Robot().top_speed",
    "astar_success": (
        "follower = PlanFollower(astar(world.grid, weights=(0.5, 0.5)), label='A*')\n"
        "rows = evaluate(world, [follower], 'double-gyre', 2.5, seeds=10, progress=False)\n"
        "answer = summarise(rows)[0]['success_rate']"
    ),
}

import json

from mqteach.cli import main


def test_reproduce_writes_figures_and_claims(tmp_path, capsys):
    out = tmp_path / "figs"
    assert (
        main(["reproduce", "--out", str(out), "--runs", "2", "--episodes", "300", "--no-progress"])
        == 0
    )
    for name in ("fig2_paths.png", "fig3_learning_curves.png", "fig4_policies.png"):
        data = (out / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000
    claims = json.loads((out / "claims.json").read_text())
    assert claims["runs"] == 2 and claims["episodes"] == 300
    assert claims["window"] == 150  # half the run: the first and last windows never overlap
    assert [s["strategy"] for s in claims["summary"]] == [
        "epsilon-greedy",
        "adaptive-epsilon",
        "softmax",
    ]
    assert claims["optimal_expected_steps"] > 0
    md = (out / "claims.md").read_text()
    assert "collision-free" in md and "holds" in md
    assert "first and last 150 episodes" in md and "mean steps, last 150" in md
    assert "wrote" in capsys.readouterr().out
    assert sorted(p.name for p in tmp_path.iterdir()) == ["figs"]  # no temporary left

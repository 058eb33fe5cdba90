"""Every default is defined once: the library's modules, the CLI and the widgets read
the training defaults from mqteach.learn.config (the record of TrainConfig) and never
restate the numbers. Read from the source (ast), so a restated default fails here."""

from __future__ import annotations

import ast
import inspect
from collections import defaultdict
from pathlib import Path

import mqteach
from mqteach.learn import config

ROOT = Path(mqteach.__file__).parent
# Parameters whose default is a training default of mqteach.learn.config: a literal default
# for them anywhere in the library is a second definition.
TRAINING = {"weights", "strategy", "episodes", "alpha", "gamma", "max_steps", "q_init"}
# Known-answer models: their published fronts are computed at their own gamma (0.99).
OWN_GAMMA = {"deep_sea_treasure_front", "fruit_tree_front"}


def modules():
    for path in sorted(ROOT.rglob("*.py")):
        if not {"grading", "exercises"} & set(path.parts):
            yield path, ast.parse(path.read_text())


def defaults(fn: ast.FunctionDef):
    a = fn.args
    pos = a.posonlyargs + a.args
    yield from zip(pos[len(pos) - len(a.defaults) :], a.defaults)
    yield from ((k, d) for k, d in zip(a.kwonlyargs, a.kw_defaults) if d is not None)


def test_no_signature_restates_a_training_default():
    found = []
    for path, tree in modules():
        for fn in ast.walk(tree):
            if not isinstance(fn, ast.FunctionDef | ast.AsyncFunctionDef):
                continue
            for arg, default in defaults(fn):
                literal = isinstance(default, ast.Constant | ast.Tuple | ast.List)
                if arg.arg not in TRAINING or not literal or ast.literal_eval(default) is None:
                    continue
                if arg.arg == "gamma" and fn.name in OWN_GAMMA:
                    continue
                found.append(f"{path.relative_to(ROOT)}:{fn.lineno} {fn.name}({arg.arg}=...)")
    assert not found, "literal training defaults (use mqteach.learn.config's): " + ", ".join(found)


def test_the_default_weights_are_written_once():
    found = []
    for path, tree in modules():
        for node in ast.walk(tree):
            if isinstance(node, ast.Tuple | ast.List) and len(node.elts) == 2:
                try:
                    value = ast.literal_eval(node)
                except ValueError:
                    continue
                if value in ((0.5, 0.5), [0.5, 0.5]):
                    found.append(f"{path.relative_to(ROOT)}:{node.lineno}")
    assert [f.split(":")[0] for f in found] == [str(Path("learn") / "config.py")], found


def test_each_named_default_and_the_planner_list_are_defined_in_one_module():
    where = defaultdict(list)
    for path, tree in modules():
        for node in tree.body:
            targets = node.targets if isinstance(node, ast.Assign) else []
            for t in targets:
                if isinstance(t, ast.Name) and (t.id.startswith("DEFAULT_") or t.id == "PLANNERS"):
                    where[t.id].append(str(path.relative_to(ROOT)))
    twice = {k: v for k, v in where.items() if len(v) > 1}
    assert not twice, twice
    assert where["DEFAULT_MAX_STEPS"] == ["registration.py"]
    assert where["DEFAULT_GAMMA"] == [str(Path("exact") / "dp.py")]
    assert where["PLANNERS"] == [str(Path("baselines") / "ompl_planners.py")]


def test_consumers_share_the_configs_objects():
    from mqteach import registration
    from mqteach.baselines import astar
    from mqteach.exact import dp
    from mqteach.learn import learner
    from mqteach.study import experiment

    assert registration.DEFAULT_MAX_STEPS is config.DEFAULT_MAX_STEPS == 1000
    assert learner.DEFAULT_MAX_STEPS is config.DEFAULT_MAX_STEPS
    assert config.DEFAULT_GAMMA is dp.DEFAULT_GAMMA == 0.95
    assert config.FIELDS["gamma"].default == dp.DEFAULT_GAMMA
    assert inspect.signature(astar).parameters["weights"].default is config.DEFAULT_WEIGHTS
    run = inspect.signature(experiment.run_experiment).parameters
    for name in ("episodes", "weights", "alpha", "gamma", "seed"):
        assert run[name].default == config.FIELDS[name].default, name
    assert run["runs"].default == experiment.RUNS.default == experiment.DEFAULT_RUNS

"""The package's shape: light to import, lazy heavy parts, the promised names."""

import subprocess
import sys

import mqteach

HEAVY = ["matplotlib", "gymnasium", "ipywidgets", "pymunk", "ompl", "numba", "IPython"]


def test_import_mqteach_loads_no_heavy_dependency():
    code = (
        "import sys, mqteach\n"
        f"loaded = [m for m in {HEAVY!r} if m in sys.modules]\n"
        "print(','.join(loaded))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "", f"import mqteach loaded {out.stdout.strip()}"


def test_promised_names():
    for name in [
        "GridWorld", "MOMDP", "value_iteration", "policy_evaluation", "pareto_front",
        "most_likely_path", "DriftGridEnv", "from_toy_text", "maps", "plotting",
    ]:  # fmt: skip
        assert getattr(mqteach, name) is not None
    assert callable(mqteach.GridWorld.from_ascii)
    assert callable(mqteach.maps.wei_ni_2019)


def test_unknown_attribute_is_an_attribute_error():
    try:
        mqteach.no_such_thing  # noqa: B018
    except AttributeError as err:
        assert "no_such_thing" in str(err)
    else:
        raise AssertionError("expected AttributeError")


def test_cli_lists_its_commands():
    out = subprocess.run(
        [sys.executable, "-m", "mqteach.cli", "--help"], capture_output=True, text=True
    )
    assert "reproduce" in out.stdout and "drift" in out.stdout

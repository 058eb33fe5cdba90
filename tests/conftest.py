import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = ROOT / "notebooks"


@pytest.fixture(scope="session")
def root() -> Path:
    return ROOT


def require_or_skip(reason: str):
    """Skip, or fail when CI asks that nothing be skipped (MQTEACH_REQUIRE_BROWSER=1)."""
    if os.environ.get("MQTEACH_REQUIRE_BROWSER") == "1":
        pytest.fail(f"required in CI but unavailable: {reason}")
    pytest.skip(reason)

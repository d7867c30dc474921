"""Shared helpers of the Python package's tests."""

import gzip
import os
import shutil
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[3]
DATA = REPO / "crates" / "gyronoise" / "tests" / "data"


def load_column(path: Path) -> np.ndarray:
    """The first column of a text file, without comment lines (gzip by extension)."""
    opener = gzip.open if path.suffix == ".gz" else open
    with opener(path, "rt") as f:
        vals = [float(line.split()[0]) for line in f if line.strip() and not line.lstrip().startswith("#")]
    return np.array(vals)


@pytest.fixture(scope="session")
def cli() -> str:
    """The gyronoise binary: $GYRONOISE_CLI, else target/release or target/debug."""
    env = os.environ.get("GYRONOISE_CLI")
    if env:
        return env
    for profile in ("release", "debug"):
        p = REPO / "target" / profile / "gyronoise"
        if p.exists():
            return str(p)
    found = shutil.which("gyronoise")
    if found:
        return found
    pytest.fail("no gyronoise binary: run `cargo build --release` or set GYRONOISE_CLI")

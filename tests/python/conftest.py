"""Shared set-up of the Python tests, run by tests/fmu.rs and tests/python_module.rs
(scripts/test installs FMPy, pytest, pandas and maturin into a venv under ~/.cache/hydropos/).

HYDROPOS_BIN names the command line built by cargo, HYDROPOS_ROOT the repository.
"""
import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(os.environ.get("HYDROPOS_ROOT", Path(__file__).resolve().parents[2]))
BIN = os.environ.get("HYDROPOS_BIN", "hydropos")


def hydropos(*args, check=True):
    """Runs the command line in the repository's root; its completed process."""
    p = subprocess.run([BIN, *map(str, args)], cwd=ROOT, capture_output=True, text=True)
    if check and p.returncode != 0:
        raise AssertionError(f"hydropos {' '.join(map(str, args))} failed: {p.stderr}")
    return p


@pytest.fixture(scope="session")
def root():
    return ROOT

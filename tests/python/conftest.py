"""Shared fixtures of the fmpy tests.

The tests use the release artefacts: ``target/fmu/AeroDeckSection.fmu``,
``target/fmu/AeroDeckForces.fmu`` and ``target/release/aerodeck``. The session fixture runs
``cargo run --release -p fmu-build`` (a no-op when up to date), so the tests never use stale
binaries; its build of ``-p aerodeck -p fmu-build`` makes the CLI too. Set
``AERODECK_NO_BUILD=1`` to use the binaries as they are.
"""

import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
TARGET = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))


@pytest.fixture(scope="session")
def built():
    if os.environ.get("AERODECK_NO_BUILD") != "1":
        subprocess.run(["cargo", "run", "--release", "-p", "fmu-build"], cwd=ROOT, check=True)
    paths = {
        "section": TARGET / "fmu" / "AeroDeckSection.fmu",
        "forces": TARGET / "fmu" / "AeroDeckForces.fmu",
        "strip16": TARGET / "fmu" / "AeroDeckStrip16.fmu",
        "cli": TARGET / "release" / "aerodeck",
    }
    for name, path in paths.items():
        assert path.exists(), f"{name}: {path} missing (build with `cargo run --release -p fmu-build`)"
    return paths


@pytest.fixture(scope="session")
def section_fmu(built):
    return str(built["section"])


@pytest.fixture(scope="session")
def forces_fmu(built):
    return str(built["forces"])


@pytest.fixture(scope="session")
def strip_fmu(built):
    return str(built["strip16"])


@pytest.fixture(scope="session")
def cli(built):
    return str(built["cli"])


def pytest_configure(config):
    config.addinivalue_line("markers", "slow: long co-simulation (the full-bridge flutter search, minutes)")

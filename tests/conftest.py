"""Shared test set-up: tests import helpers from sibling test modules; property tests are
reproducible.

Hypothesis runs derandomised (its examples follow from each test's name and code), so CI runs the
examples a local run ran: a random example once hung CI on one machine and not on the next. Explore
with fresh random examples by ``pytest --hypothesis-profile=explore``.
"""

import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import settings

settings.register_profile("reproducible", derandomize=True, database=None)
settings.register_profile("explore", derandomize=False)
sys.path.insert(0, str(Path(__file__).parent))


def pytest_configure(config):
    if not config.getoption("hypothesis_profile", None):
        settings.load_profile("reproducible")


@pytest.fixture
def tiny_disk(tmp_path):
    """A 1 MiB tmpfs: a real full disk (needs permission to mount; skipped elsewhere)."""
    mount = tmp_path / "tiny"
    mount.mkdir()
    done = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=1m", "tmpfs", str(mount)], capture_output=True)
    if done.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {done.stderr.decode(errors='replace').strip()}")
    try:
        yield mount
    finally:
        subprocess.run(["umount", "-l", str(mount)], check=False)

"""What the Python tests of the `fonav` binary share: the repository root and the binary."""

import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]


def fonav_bin() -> Path:
    """FONAV_BIN (tools/test.sh sets it), else a release or debug build; skips without one."""
    env = os.environ.get("FONAV_BIN")
    if env:
        return Path(env)
    for profile in ("release", "debug"):
        p = ROOT / "target" / profile / "fonav"
        if p.exists():
            return p
    pytest.skip("no fonav binary: build it or set FONAV_BIN")

"""The library type-checks: ``python -m mypy`` (configured in pyproject.toml) finds nothing.

This is how CI runs the type checker: CI runs the README's test command, which runs pytest.
"""

import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).parent.parent
PYPROJECT = ROOT / "pyproject.toml"


def _mypy_config() -> dict:
    return tomllib.loads(PYPROJECT.read_text())["tool"]["mypy"]


def test_mypy_finds_no_errors_in_the_library():
    pytest.importorskip("mypy", reason="mypy (in the 'test' extra) is needed to type-check")
    run = subprocess.run(
        [sys.executable, "-m", "mypy"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=600,
    )
    out = run.stdout + run.stderr
    assert run.returncode == 0, f"mypy reports errors:\n{out}"
    # it checked the library, not an empty selection
    n_modules = len(list((ROOT / "lctgames").rglob("*.py")))
    assert f"no issues found in {n_modules} source files" in out, out


def test_mypy_ignores_only_named_third_party_modules():
    config = _mypy_config()
    assert config["files"] == ["lctgames"]
    assert "ignore_missing_imports" not in config, "ignore missing imports per module only"
    assert "ignore_errors" not in config
    for override in config.get("overrides", []):
        modules = override["module"]
        modules = [modules] if isinstance(modules, str) else modules
        if override.get("ignore_missing_imports"):
            assert not [m for m in modules if m.startswith("lctgames")], override
        assert not override.get("ignore_errors"), f"no library module is skipped: {override}"

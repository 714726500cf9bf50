"""The package's layout is a checked contract: layers, no circles, sizes, private names."""

import shutil
import subprocess
import sys
from pathlib import Path

import analysis_scripts
import pytest

ROOT = Path(__file__).parent.parent


def _structure():
    module = analysis_scripts.load("structure")
    return module.measure(ROOT / "lctgames", ROOT / "pyproject.toml")


STRUCTURE = _structure()


def test_import_linter_contracts_hold():
    # the layers contract and the acyclic contract of pyproject.toml ([tool.importlinter])
    exe = shutil.which("lint-imports", path=str(Path(sys.executable).parent))
    if exe is None:
        pytest.skip("import-linter is needed for the layer contracts (pip install -e '.[test]')")
    out = subprocess.run(
        [exe, str(ROOT / "pyproject.toml")], cwd=ROOT, capture_output=True, text=True
    )
    assert out.returncode == 0, out.stdout[-3000:]


def test_no_import_circle_and_nothing_imports_back_up():
    assert STRUCTURE.circles == []
    assert STRUCTURE.back_up == []


def test_no_private_name_is_imported_from_another_module():
    assert STRUCTURE.private_imports == []


def test_sizes_stay_readable():
    assert STRUCTURE.largest_modules[0][1] <= 900, STRUCTURE.largest_modules[0]
    assert STRUCTURE.longest_functions[0][2] <= 150, STRUCTURE.longest_functions[0]
    assert len(STRUCTURE.top_level_modules) <= 6, STRUCTURE.top_level_modules
    assert STRUCTURE.rooms <= 20 and STRUCTURE.floors <= 12

"""The scripts of ``analysis/`` as modules, for the tests that check the documents they
render (the scripts are not part of the package)."""

import functools
import importlib.util
import sys
from pathlib import Path

ANALYSIS = Path(__file__).parent.parent / "analysis"


@functools.cache
def load(name: str):
    """``analysis/<name>.py`` imported as the module ``name`` (registered in
    ``sys.modules``, which dataclasses defined in the script need), once per session."""
    spec = importlib.util.spec_from_file_location(name, ANALYSIS / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module

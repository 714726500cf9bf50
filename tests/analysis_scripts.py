"""The scripts of ``analysis/`` as modules, for the tests that check the documents they
render (the scripts are not part of the package)."""

import functools
import importlib.util
import json
import sys
from pathlib import Path

from lctgames.core.generated import generated_section

ROOT = Path(__file__).parent.parent
ANALYSIS = ROOT / "analysis"
RESULTS = ROOT / "docs" / "results"


@functools.cache
def load(name: str):
    """``analysis/<name>.py`` imported as the module ``name`` (registered in
    ``sys.modules``, which dataclasses defined in the script need), once per session."""
    spec = importlib.util.spec_from_file_location(name, ANALYSIS / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


def recorded(name: str) -> dict:
    """The recorded results ``docs/results/<name>``."""
    return json.loads((RESULTS / name).read_text(encoding="utf-8"))


def assert_section_is_rendered(page: str, script, results) -> None:
    """The generated section ``script.SECTION`` of the page ``page`` (relative to the
    project root) is what ``script.render_section(results)`` makes."""
    text = (ROOT / page).read_text(encoding="utf-8")
    assert generated_section(text, script.SECTION, page) == script.render_section(results).strip(
        "\n"
    )

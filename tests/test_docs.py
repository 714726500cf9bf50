"""The examples in the README and in docstrings run and say what they claim."""

import doctest
import re
from pathlib import Path

import numpy as np

import lctgames.equilibria

README = Path(__file__).parent.parent / "README.md"


def test_readme_library_example_runs(capsys):
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    assert blocks
    namespace = {}
    for code in blocks:
        exec(compile(code, str(README), "exec"), namespace)
    out = capsys.readouterr().out
    assert "[0.667 0.333]" in str(
        np.round(namespace["nash_equilibria"](namespace["hd"]).ess()[0].p, 3)
    )
    assert out.strip()


def test_docstring_examples():
    failures, tried = doctest.testmod(lctgames.equilibria)
    assert tried > 0 and failures == 0

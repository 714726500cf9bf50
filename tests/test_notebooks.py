"""Execute every notebook in notebooks/ as a reader would (inline plots) with small sizes
(LCTGAMES_QUICK=1), and check what comes out: every plotting cell shows an image, no cell
has an error, nothing is written to stderr (warnings)."""

import re
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

NOTEBOOKS = sorted((Path(__file__).parent.parent / "notebooks").glob("*.ipynb"))

#: A cell that draws: it makes or shows a matplotlib figure, or calls a figure function.
PLOTTING = re.compile(r"\bplt\.(subplots|figure|show)\b|\b(game_heatmap|tree_figure)\(")


def _execute(nb, tmp_path, monkeypatch):
    monkeypatch.setenv("LCTGAMES_QUICK", "1")
    # The kernel must choose its own (inline) backend, as it does for a reader: a
    # backend forced from outside would hide exactly the bug this test is for.
    monkeypatch.delenv("MPLBACKEND", raising=False)
    client = NotebookClient(
        nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}}
    )
    client.execute()
    return nb


def problems(nb) -> list[str]:
    """Everything wrong with an executed notebook's outputs, as messages."""
    out = []
    for k, cell in enumerate(nb.cells):
        if cell.cell_type != "code":
            continue
        outputs = cell.get("outputs", [])
        for o in outputs:
            if o.output_type == "error":
                out.append(f"cell {k}: error {o.ename}: {o.evalue}")
            if o.output_type == "stream" and o.name == "stderr":
                out.append(f"cell {k}: stderr: {o.text.strip()[:200]}")
        if PLOTTING.search(cell.source):
            images = [
                o
                for o in outputs
                if o.output_type in ("display_data", "execute_result") and "image/png" in o.data
            ]
            if not images:
                out.append(f"cell {k}: a plotting cell without an image/png output")
    return out


def test_there_are_notebooks_and_the_readme_names_each():
    readme = (Path(__file__).parent.parent / "README.md").read_text()
    assert len(NOTEBOOKS) >= 4
    assert [p.stem for p in NOTEBOOKS if f"`{p.stem}`" not in readme] == []


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_runs_and_every_plot_renders(path, tmp_path, monkeypatch):
    nb = nbformat.read(path, as_version=4)
    # Stored notebooks carry no outputs (no bulky diffs).
    assert all(not c.get("outputs") for c in nb.cells if c.cell_type == "code"), path
    plotting = [c for c in nb.cells if c.cell_type == "code" and PLOTTING.search(c.source)]
    assert plotting, f"{path.name} has no plotting cell"
    _execute(nb, tmp_path, monkeypatch)
    assert problems(nb) == []


def test_the_checks_fail_on_a_missing_plot_an_error_and_a_warning(tmp_path, monkeypatch):
    """The same checks on a notebook made to fail: a figure closed before it is shown,
    a warning, and an exception (the last cell would not run)."""
    cells = [
        "import warnings\nimport matplotlib.pyplot as plt\n"
        "from lctgames.figures.plotting import paper_style",
        "with paper_style():\n    fig, ax = plt.subplots()\n    ax.plot([0, 1])\nplt.show()",
        "fig, ax = plt.subplots()\nax.plot([0, 1])\nplt.close(fig)",
        "warnings.warn('something is off')",
        "raise ValueError('boom')",
    ]
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(s) for s in cells])
    client = NotebookClient(
        nb,
        timeout=120,
        kernel_name="python3",
        allow_errors=True,
        resources={"metadata": {"path": str(tmp_path)}},
    )
    monkeypatch.delenv("MPLBACKEND", raising=False)
    client.execute()
    found = problems(nb)
    assert not any(m.startswith("cell 1:") for m in found), found  # the good plot renders
    assert "cell 2: a plotting cell without an image/png output" in found
    assert any(m.startswith("cell 3: stderr") and "something is off" in m for m in found)
    assert any(m.startswith("cell 4: error ValueError") for m in found)

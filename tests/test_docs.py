"""The examples in the README and in docstrings run and say what they claim."""

import doctest
import re
from pathlib import Path

import numpy as np

import lctgames.equilibria.nash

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
    failures, tried = doctest.testmod(lctgames.equilibria.nash)
    assert tried > 0 and failures == 0


# --------------------------------------------------------------------------- docs/

ROOT = Path(__file__).parent.parent
DOCS = ROOT / "docs"
#: What a user has: the package, its notebooks, README and docs.
USER_FILES = (
    sorted((ROOT / "lctgames").rglob("*.py"))
    + sorted((ROOT / "notebooks").glob("*.ipynb"))
    + sorted((ROOT / "paper_figures").glob("*"))
    + sorted(DOCS.glob("*.md"))
    + [README]
)


def test_nothing_refers_to_files_users_do_not_have():
    for path in USER_FILES:
        text = path.read_text()
        for word in ("DESIGN.md", "ANCHORS", "shared/", "seeds/", "seed 00", "Seed 00"):
            assert word not in text, f"{path.relative_to(ROOT)} mentions {word}"


def _links(path: Path) -> list[str]:
    return [t for t in re.findall(r"\]\(([^)#]+)\)", path.read_text()) if "://" not in t]


def test_readme_links_every_doc_and_every_link_resolves():
    linked = {(README.parent / t).resolve() for t in _links(README)}
    for doc in DOCS.glob("*.md"):
        assert doc.resolve() in linked, f"README does not link {doc.name}"
    for path in [README, *DOCS.glob("*.md")]:
        for target in _links(path):
            assert (path.parent / target).exists(), f"{path.name}: broken link {target}"


NUM = r"\d+\.\d+"
RANGE = rf"{NUM}(?:\s*[–-]\s*{NUM})?"
CITED = {
    "section": rf"[Tt]hesis(?:'s)?\s+(?:§\s*|section\s+)({RANGE}(?:\s*(?:,|and)\s*§?\s*{RANGE})*)",
    "chapter": r"[Tt]hesis(?:'s)?\s+(?:ch\.|chapter)\s*(\d+)",
    "figure": rf"\b(?:Figures?|Figs?\.)\s*({RANGE}(?:\s*(?:,|and)\s*{RANGE})*)",
    "table": rf"\bTables?\s*({RANGE})",
    "eq": rf"\beqs?\.\s*({RANGE})",
    "algorithm": r"\bAlgorithms?\s+(\d(?:\s*(?:and|,)\s*\d)*)",
}


def _numbers(text: str) -> set[str]:
    """'4.2–4.4, 6.1 and 6.5' -> {'4.2', '4.3', '4.4', '6.1', '6.5'}; '1 and 2' -> {'1', '2'}."""
    out = set()
    for a, b in re.findall(r"(\d+(?:\.\d+)?)(?:\s*[–-]\s*(\d+(?:\.\d+)?))?", text):
        if b and "." in a:
            (ca, na), (cb, nb) = a.split("."), b.split(".")
            assert ca == cb, text
            out |= {f"{ca}.{k}" for k in range(int(na), int(nb) + 1)}
        else:
            out.add(a)
            if b:
                out.add(b)
    return out


def test_every_thesis_citation_in_the_package_resolves_in_the_references():
    """Each thesis section, chapter, figure, table, equation and algorithm cited in a help
    text, docstring, figure title or notebook is in docs/references.md's thesis map."""
    table = DOCS.joinpath("references.md").read_text().split("## The thesis, section by section")
    assert len(table) == 2
    rows = [r for r in table[1].splitlines() if r.startswith("| ") and "---" not in r]
    cells = " ".join(r.split("|")[1] for r in rows)  # the "thesis" column
    covered = {
        "section": _numbers(" ".join(re.findall(rf"§({RANGE})", cells))),
        "chapter": set(re.findall(r"ch\. (\d+)", cells)),
        "figure": _numbers(" ".join(re.findall(rf"Figures? ({RANGE})", cells))),
        "table": _numbers(" ".join(re.findall(rf"Tables? ({RANGE})", cells))),
        "eq": _numbers(" ".join(re.findall(rf"eqs?\. ({RANGE})", cells))),
        "algorithm": set(re.findall(r"Algorithm (\d)", cells)),
    }
    assert all(covered.values()), covered
    # sections imply their chapters
    covered["chapter"] |= {s.split(".")[0] for s in covered["section"]}
    blob = "\n".join(p.read_text() for p in USER_FILES if p.name != "references.md")
    cited = {k: set() for k in CITED}
    for kind, pattern in CITED.items():
        for m in re.finditer(pattern, blob):
            cited[kind] |= _numbers(m.group(1))
    assert cited["section"] and cited["figure"] and cited["algorithm"]
    for kind in CITED:
        missing = cited[kind] - covered[kind]
        assert not missing, f"thesis {kind}(s) cited but not in docs/references.md: {missing}"


def test_verdict_examples_produce_their_verdicts(cli, monkeypatch):
    """The commands of docs/verdicts.md, run as written, give the verdict each claims."""
    import json
    import shlex

    monkeypatch.chdir(ROOT)
    text = DOCS.joinpath("verdicts.md").read_text()
    examples = re.findall(r"```bash\n(lctgames check [^\n]+)\n# -> (\S+)\n```", text)
    assert {v for _, v in examples} == {"converged", "converged-elsewhere", "not-converged"}
    runs = {}
    for command, verdict in examples:
        code, out, err = cli(*shlex.split(command)[1:], "--json")
        assert code == 0, err
        d = runs[command] = json.loads(out)
        assert d["verdict"] == verdict, command
        # the output the page shows after the command is this run's
        shown = re.search(r"final mix \(.*?\): (.+)", text.split(command)[1].split("```bash")[0])
        if shown:
            mix = ", ".join(
                f"{m} {v:.3f}" for m, v in zip(d["methods"], d["final_mix"], strict=True)
            )
            assert shown.group(1) == mix, command
    # "Erev-Roth on Hawk-Dove ... flattens at X hawks": the erev-roth example's final mix
    flat = re.search(r"flattens at ([\d.]+) hawks", " ".join(text.split()))
    erev = next(c for c, _ in examples if "erev-roth" in c)
    assert f"{runs[erev]['final_mix'][0]:.2f}" == flat.group(1)


def test_ei_estimator_doc_numbers_come_from_the_demo_data():
    from lctgames.events import intervals
    from lctgames.events.ei import cell_stats, event_ei, method_stats
    from lctgames.experiments.foraging import default_demo_events

    text = DOCS.joinpath("ei-estimators.md").read_text()
    log = default_demo_events(seed=0)
    ms = method_stats(log, weight=1.0)
    cells = cell_stats(log, weight=1.0)
    iv = intervals(log)
    ei = event_ei(log, 1.0)
    ok = ~np.isnan(ei)
    for k, m in enumerate(ms.methods):
        sel = ok & (log.method == m)
        ratio = (iv.active[sel] + log.cost[sel]).mean() / (iv.active[sel] + iv.passive[sel]).mean()
        assert f"| {m} | {ms.summaries[k].mean:.3f} | {ratio:.3f} |" in text
    assert f"{-cells.ei_ratio[0, 0]:.4f}" in text  # the demo's -EI cell quoted at the top
    assert f"{np.mean(ei[ok] > 1):.0%} of the events have EI > 1" in text


def _weight_default(command: str) -> float | None:
    from lctgames.cli import build_parser

    sub = build_parser()._defaults["_subparsers"][command]
    (action,) = [a for a in sub._actions if "--weight" in a.option_strings]
    return action.default


def test_readme_weight_defaults_are_the_commands_defaults():
    """The README's units paragraph names w = 1 for the log commands, maze and patrol, and
    0 for forage's EI learner: what the parsers (and behind them the code) use."""
    from lctgames.sim.contract import get_simulator

    text = " ".join((ROOT / "README.md").read_text(encoding="utf-8").split())
    assert "its EI learner's `--weight` defaults to 0" in text
    assert _weight_default("demo") == 1.0 and _weight_default("tree") == 1.0
    assert _weight_default("build") is None  # None: 1, resolved in lctgames.cli.common
    assert get_simulator("forage").default_weight == 0.0
    assert get_simulator("maze").default_weight == get_simulator("patrol").default_weight == 1.0


def test_readme_command_table_has_a_row_for_every_command():
    """Every command of ``lctgames --help`` has a row in the README's command table, and
    the options a newcomer looked for there are in their command's row."""
    from lctgames.cli import build_parser

    rows = [
        line
        for line in (ROOT / "README.md").read_text(encoding="utf-8").splitlines()
        if line.startswith("| `lctgames ")
    ]
    for name in build_parser()._defaults["_subparsers"]:
        assert any(re.match(rf"\| `lctgames {re.escape(name)}[ `]", r) for r in rows), name
    wanted = {
        "equilibria": ("--exact", "--plot", "--progress"),
        "sweep": ("--dry-run", "--allow-code"),
        "check": ("--no-predict",),
    }
    for name, options in wanted.items():
        text = " ".join(r for r in rows if r.startswith(f"| `lctgames {name} "))
        for option in options:
            assert option in text, (name, option)


def test_architecture_names_every_built_in_simulator():
    from lctgames.sim.contract import simulators

    text = " ".join((ROOT / "docs" / "architecture.md").read_text(encoding="utf-8").split())
    line = re.search(r"Every built-in simulator \(([^)]*)\)", text).group(1)
    # the package's own (other tests register toy worlds in the same registry)
    families = {
        info.simulate.__module__.split(".")[2]
        for info in simulators().values()
        if info.simulate.__module__.startswith("lctgames.sim.")
    }
    assert len(families) >= 4
    for family in families:
        assert f"`lctgames.sim.{family}`" in line, family

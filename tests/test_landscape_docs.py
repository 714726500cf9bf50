"""docs/population-game.md says what its recorded results say (its generated section is
rendered from docs/results/ by analysis/landscape_reproduction.py)."""

import json
from pathlib import Path

import analysis_scripts

from lctgames.core.generated import generated_section

ROOT = Path(__file__).parent.parent


def _reproduction():
    return analysis_scripts.load("landscape_reproduction")


def test_the_generated_section_is_rendered_from_the_recorded_results():
    rep = _reproduction()
    page = (ROOT / "docs" / "population-game.md").read_text(encoding="utf-8")
    section = generated_section(page, rep.SECTION, "docs/population-game.md")
    assert section == rep.render_section(rep.load_results()).strip("\n")


def test_the_recorded_results_are_complete_analyses():
    rep = _reproduction()
    for d in rep.load_results():
        assert len(d["points"]) == 15 and d["step"] == 0.25
        assert d["equilibria"] and d["predicted"]["mix"] and d["learned"]["mix"]
        assert abs(sum(d["learned"]["mix"]) - 1) < 1e-9
        assert d["tv_learned_predicted"] is not None


def _causes():
    return analysis_scripts.load("maze_landscape_causes")


def test_the_maze_causes_section_is_rendered_from_its_recorded_results():
    causes = _causes()
    page = (ROOT / "docs" / "population-game.md").read_text(encoding="utf-8")
    section = generated_section(page, causes.SECTION, "docs/population-game.md")
    d = json.loads(causes.RESULT.read_text(encoding="utf-8"))
    assert not d["quick"] and len(d["experiments"]) >= 10
    assert section == causes.render_section(d).strip("\n")

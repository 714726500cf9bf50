"""docs/population-game.md says what its recorded results say (its generated section is
rendered from docs/results/ by analysis/landscape_reproduction.py)."""

import json

import analysis_scripts


def _reproduction():
    return analysis_scripts.load("landscape_reproduction")


def test_the_generated_section_is_rendered_from_the_recorded_results():
    rep = _reproduction()
    analysis_scripts.assert_section_is_rendered("docs/population-game.md", rep, rep.load_results())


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
    d = json.loads(causes.RESULT.read_text(encoding="utf-8"))
    assert not d["quick"] and len(d["experiments"]) >= 10
    analysis_scripts.assert_section_is_rendered("docs/population-game.md", causes, d)

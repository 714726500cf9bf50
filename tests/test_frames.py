"""ASCII frames of the grid worlds: one drawing and one legend format for maze and patrol."""

import numpy as np
import pytest

from lctgames.sim.grid import AGENT_SYMBOLS, agent_range, draw_frame, legend
from lctgames.sim.maze.world import LEGEND as MAZE
from lctgames.sim.patrol.world import LEGEND as PATROL


def test_draw_frame_puts_each_agent_on_its_cell():
    grid = np.array([list("#####"), list("#...#"), list("#####")])
    assert draw_frame(grid, [6, 8]) == "#####\n#0.1#\n#####"
    assert draw_frame(grid, [6, 8], ["*", "+"]) == "#####\n#*.+#\n#####"
    assert draw_frame(grid, []) == "#####\n#...#\n#####"
    assert grid[1, 1] == "."  # the map itself is not drawn on
    many = draw_frame(np.full((1, 40), "."), np.arange(37))
    assert many[:36] == AGENT_SYMBOLS and many[36] == "0"  # symbols repeat after 36


@pytest.mark.parametrize(("n", "text"), [(1, "0"), (10, "0-9"), (11, "0-9 a"), (36, "0-9 a-z")])
def test_agent_range(n, text):
    assert agent_range(n) == text


def test_legend_wraps_between_entries():
    items = [(c, f"meaning {c}") for c in "abcdefghij"]
    text = legend(items, width=40)
    lines = text.splitlines()
    assert lines[0].startswith("legend: a meaning a")
    assert all(len(ln) <= 40 for ln in lines)
    assert all(ln.startswith(" " * len("legend: ")) for ln in lines[1:])
    assert " ".join(text.replace("legend:", "").split()) == " ".join(
        f"{c} meaning {c}" for c in "abcdefghij"
    )


def test_maze_and_patrol_legends_share_the_format():
    for text in (MAZE, PATROL):
        assert text.startswith("legend: # wall")
        assert all(ln.startswith(" " * 8) for ln in text.splitlines()[1:])
    assert "0-9 a-z agent patrolling" in PATROL and "0-9 a-j agent" in MAZE

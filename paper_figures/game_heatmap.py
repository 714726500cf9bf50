"""Paper figure family 'game_heatmap' (see lctgames.figures.game_heatmap)."""

from _run import main

if __name__ == "__main__":
    main("game_heatmap")

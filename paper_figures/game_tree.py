"""Paper figure family 'game_tree' (see lctgames.figures.game_tree)."""

from _run import main

if __name__ == "__main__":
    main("game_tree")

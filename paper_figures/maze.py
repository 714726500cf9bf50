"""Paper figure family 'maze' (see lctgames.figures.maze)."""

from _run import main

if __name__ == "__main__":
    main("maze")

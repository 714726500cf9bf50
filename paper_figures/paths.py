"""Paper figure family 'paths' (see lctgames.figures.paths)."""

from _run import main

if __name__ == "__main__":
    main("paths")

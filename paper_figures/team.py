"""Paper figure family 'team' (see lctgames.figures.team)."""

from _run import main

if __name__ == "__main__":
    main("team")

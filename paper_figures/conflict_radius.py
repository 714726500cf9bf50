"""Paper figure family 'conflict_radius' (see lctgames.figures.conflict_radius)."""

from _run import main

if __name__ == "__main__":
    main("conflict_radius")

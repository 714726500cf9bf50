"""Paper figure family 'foraging' (see lctgames.figures.foraging)."""

from _run import main

if __name__ == "__main__":
    main("foraging")

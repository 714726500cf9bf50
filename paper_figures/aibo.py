"""Paper figure family 'aibo' (see lctgames.figures.aibo)."""

from _run import main

if __name__ == "__main__":
    main("aibo")

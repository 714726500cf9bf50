"""Paper figure family 'population' (see lctgames.figures.population)."""

from _run import main

if __name__ == "__main__":
    main("population")

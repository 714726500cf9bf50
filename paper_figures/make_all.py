"""Regenerate every paper figure (the same as ``lctgames figures``)."""

from _run import main

if __name__ == "__main__":
    main(None)

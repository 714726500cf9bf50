"""lctgames.gambit."""

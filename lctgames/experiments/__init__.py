"""lctgames.experiments."""

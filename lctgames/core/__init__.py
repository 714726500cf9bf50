"""lctgames.core."""

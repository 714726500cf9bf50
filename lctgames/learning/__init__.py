"""lctgames.learning."""

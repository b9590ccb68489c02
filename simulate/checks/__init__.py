"""The checks a take is held to."""

"""Speed and scale measurements (not tests)."""

"""lwa4_drake test suite."""

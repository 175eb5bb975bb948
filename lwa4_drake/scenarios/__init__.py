"""Package data: the shipped scenario files (Section 6 of the paper)."""

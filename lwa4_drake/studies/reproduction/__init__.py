"""`lwa4-sim reproduce`: the paper's Section 6 claims, measured, and REPORT.md."""

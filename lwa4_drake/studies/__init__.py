"""Many runs: the Section 6 sweeps and reproduction, the benchmark, seeded campaigns on Dask."""

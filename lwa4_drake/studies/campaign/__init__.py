"""Campaigns: random scenes, every method on each, run on Dask."""

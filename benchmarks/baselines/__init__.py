"""Baseline solvers for the side-by-side benchmark (benchmarks/bench_baselines.py)."""

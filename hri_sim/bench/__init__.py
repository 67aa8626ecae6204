"""Benchmarks behind ``hri-sim bench``: medians over many runs, with the machine named."""

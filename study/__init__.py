"""Simulated participant studies: design, parallel resumable runs, statistics, figure, report."""

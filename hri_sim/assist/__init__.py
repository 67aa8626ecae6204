"""Scenario I's world: the closed loop (world), its statistics (stats), and its
files (outputs: CSV, summary, figure; recording: the Rerun .rrd)."""

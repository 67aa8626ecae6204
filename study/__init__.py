"""Simulated participant studies: design, parallel resumable runs, statistics, figure, report;
and power analyses (how many participants a study needs, by replicate simulated studies)."""

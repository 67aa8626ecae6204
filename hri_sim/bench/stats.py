"""Summaries of timing samples."""

from __future__ import annotations

import numpy as np


def timing_row(label: str, samples_ms: list[float]) -> str:
    a = np.asarray(samples_ms, dtype=float)
    return (f"{label:<28} median {np.median(a):9.3f} ms   p99 {np.percentile(a, 99):9.3f} ms   "
            f"max {a.max():9.3f} ms   n={a.size}")

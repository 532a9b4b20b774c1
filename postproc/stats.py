"""Seed statistics of run features (no YADE)."""
import math

import numpy as np


def ratio_of_means(a, b):
    """Return (mean(b) / mean(a), its standard error) for independent samples a and b (first
    order: relative variances of the two means add); the error is nan with fewer than 2 of each."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    ratio = b.mean() / a.mean()
    if min(len(a), len(b)) < 2:
        return float(ratio), math.nan
    rel_var = a.var(ddof=1) / len(a) / a.mean() ** 2 + b.var(ddof=1) / len(b) / b.mean() ** 2
    return float(ratio), float(ratio * math.sqrt(rel_var))

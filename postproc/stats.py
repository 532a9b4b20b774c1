"""Seed statistics of run features (no YADE)."""
import math

import numpy as np
from scipy import stats


def _relative_variances(a, b):
    """Return the relative variances of the means of a and b (variance / n / mean^2)."""
    return tuple(x.var(ddof=1) / len(x) / x.mean() ** 2 for x in (a, b))


def ratio_of_means(a, b):
    """Return (mean(b) / mean(a), its standard error) for independent samples a and b (first
    order: relative variances of the two means add); the error is nan with fewer than 2 of each."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    ratio = b.mean() / a.mean()
    if min(len(a), len(b)) < 2:
        return float(ratio), math.nan
    return float(ratio), float(ratio * math.sqrt(sum(_relative_variances(a, b))))


def ratio_interval(a, b, confidence=0.95):
    """Return (ratio, standard error, half width of its confidence interval) for mean(b) / mean(a).

    The half width is Student's t at the Welch-Satterthwaite degrees of freedom times the standard
    error: with 2 seeds a side the scatter itself is barely known (about 2 degrees of freedom,
    t = 4.3), so 2 standard errors would claim far more than the seeds show. nan below 2 of each."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    ratio, se = ratio_of_means(a, b)
    if math.isnan(se):
        return ratio, se, math.nan
    va, vb = _relative_variances(a, b)
    if va + vb == 0.0:
        return ratio, se, 0.0
    dof = (va + vb) ** 2 / (va ** 2 / (len(a) - 1) + vb ** 2 / (len(b) - 1))
    return ratio, se, float(stats.t.ppf(0.5 + confidence / 2, dof) * se)

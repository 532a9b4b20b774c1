"""Seed statistics of run features (no YADE)."""
import math

import numpy as np
import pandas as pd
from scipy import stats


def ratio_interval(a, b, confidence=0.95):
    """Return (mean(b) / mean(a), its standard error, half width of its confidence interval) for
    independent samples a and b; the error and the half width are nan with fewer than 2 of each,
    and all three are nan where mean(a) is 0 (a zone absent from every fill of a: no ratio).

    Standard error to first order: the relative variances of the two means add. The half width is
    Student's t at the Welch-Satterthwaite degrees of freedom times the standard error: with 2
    seeds a side the scatter itself is barely known (about 2 degrees of freedom, t = 4.3), so 2
    standard errors would claim far more than the seeds show."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    if a.mean() == 0.0:
        return math.nan, math.nan, math.nan
    ratio = float(b.mean() / a.mean())
    if min(len(a), len(b)) < 2:
        return ratio, math.nan, math.nan
    va, vb = (x.var(ddof=1) / len(x) / x.mean() ** 2 for x in (a, b))
    se = float(ratio * math.sqrt(va + vb))
    if va + vb == 0.0:
        return ratio, se, 0.0
    dof = (va + vb) ** 2 / (va ** 2 / (len(a) - 1) + vb ** 2 / (len(b) - 1))
    return ratio, se, float(stats.t.ppf(0.5 + confidence / 2, dof) * se)


def mean_interval(x, confidence=0.95, axis=0):
    """Return (the mean of samples x along `axis`, the half width of its confidence interval):
    Student's t at n - 1 degrees of freedom times the standard error (nan with one sample). Over
    seeds' curves (one row per seed) it is the band of the seed mean at every displacement."""
    x = np.asarray(x, float)
    n = x.shape[axis]
    mean = x.mean(axis=axis)
    if n < 2:
        return mean, np.full_like(mean, math.nan)
    return mean, stats.t.ppf(0.5 + confidence / 2, n - 1) * x.std(axis=axis, ddof=1) / math.sqrt(n)


def difference_interval(a, b, confidence=0.95):
    """Return (mean(b) - mean(a), its standard error, half width of its confidence interval) for
    independent samples a and b: Welch's, Student's t at the Welch-Satterthwaite degrees of freedom;
    the error and the half width are nan with fewer than 2 of each."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    diff = float(b.mean() - a.mean())
    if min(len(a), len(b)) < 2:
        return diff, math.nan, math.nan
    va, vb = a.var(ddof=1) / len(a), b.var(ddof=1) / len(b)
    se = math.sqrt(va + vb)
    if se == 0.0:
        return diff, se, 0.0
    dof = (va + vb) ** 2 / (va ** 2 / (len(a) - 1) + vb ** 2 / (len(b) - 1))
    return diff, se, float(stats.t.ppf(0.5 + confidence / 2, dof) * se)


def paired_ratio_interval(a, b, confidence=0.95):
    """Return (mean(b) / mean(a), its standard error, half width of its confidence interval) for
    paired samples (a[i] and b[i] share a seed's grains); nan error and width with fewer than 2 pairs.

    The ratio estimator's first-order error: the scatter of b[i] - ratio a[i] over the pairs, so
    what the two members of a pair share cancels; Student's t at n - 1 degrees of freedom."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    if a.shape != b.shape:
        raise ValueError(f"paired_ratio_interval: {len(a)} and {len(b)} samples are not pairs")
    ratio = float(b.mean() / a.mean())
    if len(a) < 2:
        return ratio, math.nan, math.nan
    se = float((b - ratio * a).std(ddof=1) / math.sqrt(len(a)) / abs(a.mean()))
    return ratio, se, float(stats.t.ppf(0.5 + confidence / 2, len(a) - 1) * se)


def ratio_of_means(a, b):
    """Return (mean(b) / mean(a), its standard error): ratio_interval without the interval."""
    return ratio_interval(a, b)[:2]


def change_table(df, by, reference):
    """Return one row per value of column `by` of a table of fills (studies/batch.result_row's rows):
    seeds, unstable ones, mean draft and its sd, the change (%) of the draft and the fill against
    `by` = `reference` with the standard error and the 95 % half width (none for the reference
    itself), unpaired and, over the seeds stable at both, paired (a seed's fills share its bed);
    the drag's steps and wall time relative to the reference's."""
    ok = df[df.stable]
    ref = ok[ok[by] == reference]
    rows, none = [], (1.0, math.nan, math.nan)
    for x, g in ok.groupby(by):
        row = {by: x, "seeds": len(g), "unstable": int((~df.stable & (df[by] == x)).sum()),
               "draft_N": g.draft_N.mean(), "draft_sd_N": g.draft_N.std()}
        pairs = ref.merge(g, on="seed", suffixes=("_ref", ""))
        for col, name in (("draft_N", "draft"), ("fill_mass_kg", "fill")):
            r, se, half = ratio_interval(ref[col], g[col]) if x != reference else none
            rp, sep, halfp = paired_ratio_interval(pairs[f"{col}_ref"], pairs[col]) if x != reference else none
            row.update({f"{name}_change_pct": 100 * (r - 1), f"{name}_se_pct": 100 * se, f"{name}_95_pct": 100 * half,
                        f"{name}_paired_change_pct": 100 * (rp - 1), f"{name}_paired_se_pct": 100 * sep,
                        f"{name}_paired_95_pct": 100 * halfp})
        row.update(steps_ratio=g.drag_steps.mean() / ref.drag_steps.mean(), drag_wall_s=g.drag_wall_s.mean(),
                   wall_ratio=g.drag_wall_s.mean() / ref.drag_wall_s.mean())
        rows.append(row)
    return pd.DataFrame(rows)


def least_squares(x, y):
    """Return (coefficients, their covariance matrix, residual sd) of the ordinary least-squares
    fit y = x @ coefficients (x: one row per sample; give it a column of ones for an intercept);
    the standard errors are the square roots of the covariance's diagonal."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    coef, *_ = np.linalg.lstsq(x, y, rcond=None)
    dof = len(y) - x.shape[1]
    if dof < 1:
        raise ValueError(f"least_squares: {len(y)} samples for {x.shape[1]} coefficients leave no residual")
    resid = y - x @ coef
    s2 = float(resid @ resid) / dof
    return coef, s2 * np.linalg.inv(x.T @ x), math.sqrt(s2)

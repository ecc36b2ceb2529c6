"""Summary statistics of test scores: medians, IQRs and the Mann-Whitney U test."""

import numpy as np


def summary(values):
    """Median, quartiles, IQR, mean and count of a 1-D sample (NaN-free)."""
    v = np.asarray(values, float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return {"n": 0, "median": None, "q1": None, "q3": None, "iqr": None, "mean": None}
    q1, med, q3 = np.percentile(v, [25, 50, 75])
    return {"n": int(v.size), "median": float(med), "q1": float(q1), "q3": float(q3),
            "iqr": float(q3 - q1), "mean": float(v.mean())}


def mann_whitney(a, b):
    """Two-sided Mann-Whitney U test of samples a and b: {"u": U of a, "p": p-value}.

    Identical samples (no variation at all) give p = 1; an empty sample gives None values.
    """
    from scipy.stats import mannwhitneyu

    a, b = np.asarray(a, float), np.asarray(b, float)
    if a.size == 0 or b.size == 0:
        return {"u": None, "p": None}
    res = mannwhitneyu(a, b, alternative="two-sided")
    return {"u": float(res.statistic), "p": float(res.pvalue)}


P_FLOOR = 1e-10


def format_p(p):
    """A p-value for tables. scipy's Mann-Whitney U uses the normal approximation (with the
    tie correction) for samples this large or this tied, and far in the tail that
    approximation is not accurate: two fully separated samples of 1,280 and 10 tied scores
    give 3e-282 where the exact permutation p is about 6e-25. Values below ``P_FLOOR`` are
    therefore shown as "< 1e-10"; the CSV and JSON files keep the computed value."""
    if p is None or not np.isfinite(p):
        return "-"
    return f"< {P_FLOOR:.0e}" if p < P_FLOOR else f"{p:.3g}"


def p_text(p):
    """"p = 0.61" or "p < 1e-10", for sentences."""
    s = format_p(p)
    return f"p {s}" if s.startswith("<") else f"p = {s}"


def compare(evolved, handcoded):
    """The summary table row of evolved against hand-coded final scores."""
    return {"evolved": summary(evolved), "handcoded": summary(handcoded), "mann_whitney": mann_whitney(evolved, handcoded)}

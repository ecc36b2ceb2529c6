"""The statistics behind every summary table: medians, IQRs, Mann-Whitney U, p formatting."""

import math

from gebt.analysis.stats import format_p, mann_whitney, p_text, summary


def test_summary_gives_median_and_quartiles():
    s = summary([4, 1, 3, 2, 5, float("nan")])
    assert (s["n"], s["median"], s["q1"], s["q3"], s["iqr"], s["mean"]) == (5, 3.0, 2.0, 4.0, 2.0, 3.0)
    assert summary([])["median"] is None


def test_mann_whitney_small_samples_match_the_exact_permutation_test():
    # fully separated samples of 3 and 3: U = 0, two-sided exact p = 2 / C(6, 3)
    r = mann_whitney([1, 2, 3], [4, 5, 6])
    assert r["u"] == 0 and math.isclose(r["p"], 2 / math.comb(6, 3))
    # U counts the pairs where a beats b (ties count a half): 3 > 2, 3 > 1, 2 > 1 and 2 = 2
    assert mann_whitney([2, 3], [1, 2])["u"] == 3.5
    assert mann_whitney([5, 5], [5, 5, 5]) == {"u": 3.0, "p": 1.0}
    assert mann_whitney([], [1]) == {"u": None, "p": None}


def test_p_values_below_the_floor_are_not_printed_as_exact():
    assert format_p(None) == "-"
    assert format_p(0.0123456) == "0.0123"
    assert format_p(3e-282) == "< 1e-10"
    assert format_p(float("nan")) == "-"
    assert (p_text(0.61), p_text(1e-30)) == ("p = 0.61", "p < 1e-10")


def test_mann_whitney_edge_cases():
    # Only when both samples are one and the same constant is p exactly 1 (no variation).
    assert mann_whitney([5], [5, 5]) == {"u": 1.0, "p": 1.0}
    sep = mann_whitney([5] * 6, [1] * 6)  # constant, but apart: a clear difference
    assert sep["u"] == 36 and sep["p"] < 0.01
    assert mann_whitney([1, 1, 1], [1, 1, 2])["p"] < 1
    assert mann_whitney([1, 2], []) == {"u": None, "p": None}
    one = mann_whitney([1, 2], [3])  # a sample of one is a sample
    assert one["u"] == 0 and math.isclose(one["p"], 2 / 3)


def test_summary_of_nothing_counts_zero():
    assert summary([]) == {"n": 0, "median": None, "q1": None, "q3": None, "iqr": None, "mean": None}
    assert summary([float("nan")])["n"] == 0


def test_the_p_floor_itself_is_printed():
    assert format_p(1e-10) == "1e-10" and format_p(0.99e-10) == "< 1e-10"

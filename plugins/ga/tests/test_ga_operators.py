"""Paper operators: PMX (seed 1 §5.2 worked example), eq. 14, eqs. 15–16."""

import numpy as np
import pytest

from olp_ga.paper import mutation_rate, pmx, pmx_mapping, rank_position, rank_value


def test_pmx_worked_example_of_seed1():
    p1 = [1, 2, 3, 4, 5, 6, 7, 8, 9]
    p2 = [2, 4, 5, 3, 7, 6, 9, 1, 8]
    c1, c2 = pmx(p1, p2, 3, 7)
    assert c1.tolist() == [1, 2, 4, 3, 7, 6, 9, 8, 5]
    assert c2.tolist() == [2, 3, 9, 4, 5, 6, 7, 1, 8]


def test_pmx_mapping_by_transitivity():
    # 3↔4, 7↔5, 6↔6, 9↔7 reduce to 3↔4, 9↔5, 6↔6
    assert pmx_mapping([3, 7, 6, 9], [4, 5, 6, 7]) == {3: 4, 9: 5, 6: 6}


def test_pmx_children_are_permutations():
    rng = np.random.default_rng(3)
    for _ in range(200):
        p1, p2 = rng.permutation(12), rng.permutation(12)
        a, b = sorted(rng.choice(13, 2, replace=False))
        c1, c2 = pmx(p1, p2, a, b)
        assert sorted(c1) == list(range(12)) and sorted(c2) == list(range(12))
        assert (c1[a:b] == p2[a:b]).all() and (c2[a:b] == p1[a:b]).all()


def test_eq14_values():
    # k = 1, sigma = 0.25: 1 on a layer, exp(-1/2) one sigma away, exp(-2) at a zone's centre
    y = mutation_rate([0.0, 1.0, 3.0, 0.25, 1.75, 0.5, 2.5], n_robots=3)
    assert y[:3] == pytest.approx([1.0, 1.0, 1.0])
    assert y[3:5] == pytest.approx([np.exp(-0.5)] * 2)
    assert y[5:] == pytest.approx([np.exp(-2.0)] * 2)
    assert mutation_rate(0.1, 1, k=0.5)[()] == pytest.approx(0.5 * np.exp(-0.01 / 0.125))


def test_eq15_is_the_inverse_of_the_linear_rank_cdf():
    b = 1.5
    v = np.linspace(0, 1, 11)
    r = b * v - (b - 1) * v * v  # CDF of density b - 2(b-1)v
    assert rank_value(r, b) == pytest.approx(v)
    assert rank_value(0.0, 2.0) == 0.0 and rank_value(1.0, 2.0) == pytest.approx(1.0)


def test_eq15_16_selection_distribution():
    b, size = 1.5, 10
    rng = np.random.default_rng(7)
    pos = rank_position(rank_value(rng.random(400_000), b), size)
    freq = np.bincount(pos, minlength=size) / pos.size
    # exact probability of the position counted back from the best (size-1)
    F = lambda v: b * v - (b - 1) * v * v
    back = np.arange(size)
    expected = (F((back + 1) / size) - F(back / size))[::-1]
    assert freq == pytest.approx(expected, abs=0.003)
    assert freq[-1] / freq[0] == pytest.approx(F(0.1) / (1 - F(0.9)), rel=0.03)  # best vs worst ≈ 2.6
    assert freq.argmax() == size - 1  # the best is picked most
    v = rank_value(rng.random(200_000), b)
    assert v.mean() == pytest.approx((4 - b) / 6, abs=0.003)  # mean rank fraction

"""scripts/nao-seed-table.py's odds for issue 10 part 1 (10 seeds at random: all meet the per-run
bar, median first success <= 100), held to a brute force over every subset of small seed sets."""

import importlib.util
import itertools
import math
import os
import random
import statistics

from conftest import SOURCE_DIR

_spec = importlib.util.spec_from_file_location(
    "nao_seed_table", os.path.join(SOURCE_DIR, "scripts", "nao-seed-table.py"))
table = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(table)

NEVER = float("inf")


def brute_force(runs, k, bar):
    all_meet = median = both = 0
    subsets = list(itertools.combinations(runs, k))
    for sub in subsets:
        m = all(meets for meets, _ in sub)
        med = statistics.median(first for _, first in sub) <= bar
        all_meet += m
        median += med
        both += m and med
    n = len(subsets)
    return all_meet / n, median / n, both / n


def test_the_odds_are_the_brute_force_count_over_every_subset():
    rng = random.Random(10)
    for n in (10, 11, 13, 15):
        for _ in range(20):
            # first successes on the 20-rollout grid, some never; ties and a median at the bar itself
            runs = [(rng.random() < 0.8, rng.choice([20, 40, 60, 80, 100, 100, 120, 140, 160, 300, NEVER]))
                    for _ in range(n)]
            for k in (4, 6, 10):
                got = table.part1_odds(runs, k=k, bar=100)
                want = brute_force(runs, k, 100)
                assert got == tuple(want) or all(math.isclose(g, w, rel_tol=1e-12) for g, w in zip(got, want)), \
                    (n, k, runs, got, want)


def test_a_median_exactly_at_the_bar_passes_and_one_step_over_fails():
    # 5 at 80 and 5 at 120: median 100 passes; 5 at 80 and 5 at 140: median 110 fails
    assert table.part1_odds([(True, 80)] * 5 + [(True, 120)] * 5) == (1.0, 1.0, 1.0)
    assert table.part1_odds([(True, 80)] * 5 + [(True, 140)] * 5) == (1.0, 0.0, 0.0)


def test_one_run_missing_the_bar_in_eleven_leaves_the_sets_without_it():
    runs = [(True, 40)] * 10 + [(False, 40)]
    all_meet, median, both = table.part1_odds(runs)
    assert math.isclose(all_meet, 1 / 11) and median == 1.0 and math.isclose(both, 1 / 11)


def test_fewer_runs_than_the_set_give_no_odds():
    assert table.part1_odds([(True, 20)] * 9) == (0.0, 0.0, 0.0)

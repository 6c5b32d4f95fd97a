"""bench steps: the information bound on what noisy step payoffs cost."""

import numpy as np

from bumper_mdp.bench.steps import gap_information_ratio
from bumper_mdp.mdp.model import random_model


def test_the_bound_is_one_without_noise_grows_with_it_and_not_with_the_counts():
    model = random_model(3, 2, np.random.default_rng(4))
    counts = 10.0 * model.P  # what 10 visits of each pair give, on average
    assert gap_information_ratio(model, counts, sigma=0.0) == 1.0
    ratios = [gap_information_ratio(model, counts, sigma=s) for s in (1.0, 5.0, 20.0)]
    assert 1.0 < ratios[0] < ratios[1] < ratios[2]
    # both parts of the gap's variance shrink as 1/n: more of the same data, same ratio
    assert np.isclose(gap_information_ratio(model, 4 * counts, sigma=5.0), ratios[1])

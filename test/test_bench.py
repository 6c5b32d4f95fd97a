"""
The quick benchmarks that check the maths as they time it (``bench.solvers``, ``bench.learning``).

Their figures are for docs/benchmarks.md; what is asserted here is what must hold
on any machine: the solvers agree, the learner finds Table 1's optimum.
"""

import re

from bumper_mdp.bench import learning, solvers


def test_the_solvers_bench_finds_policy_iteration_agreeing_with_brute_force_and_the_peer(
        capsys):
    solvers.main(quick=True)
    out = capsys.readouterr().out
    assert 'same optimal V in 20/20 models' in out
    peer = re.findall(r'same strategy: (\w+)', out)
    assert len(peer) == 4 and set(peer) == {'True'}, out
    # the periodic chain: ours has the true gain where relative value iteration does not
    assert 'true gain 0.5; policy iteration 0.5000' in out


def test_the_learning_bench_finds_table_1s_optimum_from_a_partial_teacher(capsys):
    learning.main(quick=True)
    out = capsys.readouterr().out
    picks = re.findall(r'learner, \w+ +picks \(1,2\) in ([\d.]+)% of seeds', out)
    assert len(picks) == 2 and all(float(p) >= 90.0 for p in picks), out
    worst = dict(re.findall(r'regressor (\w+) +median worst \|r_hat - r\| = +([\d.]+)', out))
    assert float(worst['transitions']) < float(worst['paper'])  # the paper's is biased

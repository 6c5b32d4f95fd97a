"""
Benchmarks that print figures; each compares against a baseline in the same run.

``bumper-mdp bench learning|solvers|all``; the ROS benchmarks (latency, simulator
speed-up, learner update, node pipeline) are ``bumper-mdp bench ros``.
"""


def run(name, quick=False):
    """Run one benchmark group (or all) and print its figures."""
    if name in ('learning', 'all'):
        from bumper_mdp.bench.learning import main as learning
        learning(quick)
    if name in ('solvers', 'all'):
        from bumper_mdp.bench.solvers import main as solvers
        solvers(quick)
    return 0

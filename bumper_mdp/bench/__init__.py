"""
Benchmarks that print figures; each compares against a baseline in the same run.

``bumper-mdp bench learning|teaching|steps|discovery|adaptive|solvers|rooms|ros|durability|fleet|
horizon|reactions|all``; ``steps`` learns from each step's payoff against the totals only; ``ties``
the within-tolerance confidence and its hint in the rooms' near-ties;
``discovery`` lets the robot find reactions it was never shown, in the rooms;
``ros`` runs the nodes over DDS (latency, simulator speed-up, learner update, the
node pipeline's levers, and ``durability``: the learner's sustained rate with its
journal on); ``fleet`` runs 1, 2 and 3 robots feeding one learner; ``horizon`` the
closed-loop demo with command horizons against the fixed tick; ``reactions`` the turns
of reactions closed on odometry against timed ones, on free-running worlds.
"""


def run_bench(name, quick=False):
    """Run one benchmark group (or all) and print its figures."""
    if name in ('learning', 'all'):
        from bumper_mdp.bench.learning import main as learning
        learning(quick)
    if name in ('solvers', 'all'):
        from bumper_mdp.bench.solvers import main as solvers
        solvers(quick)
    if name in ('teaching', 'all'):
        from bumper_mdp.bench.teaching import main as teaching
        teaching(quick)
    if name in ('ties', 'all'):
        from bumper_mdp.bench.ties import main as ties
        ties(quick)
    if name in ('steps', 'all'):
        from bumper_mdp.bench.steps import main as steps
        steps(quick)
    if name in ('discovery', 'all'):
        from bumper_mdp.bench.discovery import main as discovery
        discovery(quick)
    if name in ('adaptive', 'all'):
        from bumper_mdp.bench.adaptive import main as adaptive
        adaptive(quick)
    if name in ('rooms', 'all'):
        from bumper_mdp.bench.rooms import main as rooms
        rooms(quick)
    if name in ('ros', 'all'):
        from bumper_mdp.bench.ros import main as ros
        ros(quick)
    if name in ('fleet', 'all'):
        from bumper_mdp.bench.fleet import main as fleet
        fleet(quick)
    if name in ('horizon', 'all'):
        from bumper_mdp.bench.horizon import main as horizon
        horizon(quick)
    if name in ('reactions', 'all'):
        from bumper_mdp.bench.reactions import main as reactions
        reactions(quick)
    if name in ('durability', 'ros', 'all'):
        from bumper_mdp.bench.durability import main as durability
        durability(quick)
    return 0

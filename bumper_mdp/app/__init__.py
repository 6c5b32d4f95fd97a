"""The ``bumper-mdp`` command line, the demo, the hand-teaching session, reports."""

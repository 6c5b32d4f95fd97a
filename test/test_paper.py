"""``bumper-mdp reproduce-paper`` (``app.paper``): the paper's four figures and their data."""

import csv

from bumper_mdp.app.cli import main


def test_reproduce_paper_writes_figures_and_csv(tmp_path, capsys):
    assert main(['reproduce-paper', '--out', str(tmp_path), '--seed', '1']) == 0
    for n, name in enumerate(['mean_payoffs', 'probabilities', 'payoffs', 'strategies'], 1):
        assert (tmp_path / f'fig{n}_{name}.png').stat().st_size > 10_000
        assert (tmp_path / f'fig{n}_{name}.csv').exists()
    with open(tmp_path / 'fig4_strategies.csv', newline='') as f:
        rows = list(csv.reader(f))
    assert len(rows) == 101 and rows[-1][2] == '(1,2)'
    assert 'true optimum (1,2)' in capsys.readouterr().out

"""
``bumper-mdp reproduce-paper``: the paper's model example, its four figures and CSVs.

100 presentations of 30 steps on Table 1, a random pure strategy in each; the
learner runs the three stages after every presentation and solves the direct
problem on its estimates.
"""

import csv
from pathlib import Path

import numpy as np

from bumper_mdp.app.progress import Progress
from bumper_mdp.io.resources import config_path
from bumper_mdp.mdp.direct import all_strategies, brute_force
from bumper_mdp.mdp.inverse import OnlineEstimator
from bumper_mdp.mdp.model import format_strategy, load_model
from bumper_mdp.mdp.operator import simulate

PAPER_PRESENTATIONS, PAPER_STEPS = 100, 30


def run_experiment(model, seed, presentations=PAPER_PRESENTATIONS, steps=PAPER_STEPS):
    """Learn after every presentation; returns the per-presentation history."""
    rng = np.random.default_rng(seed)
    ps = simulate(model, presentations, steps, rng)
    est = OnlineEstimator(model.m, model.K)
    history = []
    with Progress(len(ps), 'reproduce-paper') as bar:
        for p in ps:
            est.update(p)
            sol = est.solve('brute')
            history.append({'P_hat': est.P_hat, 'r_hat': est.r_hat,
                            'demonstrated': est.strategies[-1],
                            'chosen': sol.strategy.tolist(), 'V_hat': sol.mean_payoff})
            bar.step()
    return history


def _write_csv(path, header, rows):
    with open(path, 'w', newline='', encoding='utf-8') as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(rows)


def reproduce(out, seed=1, model_path=None):
    """Write fig1..fig4 as PNG and CSV into ``out``; prints a summary."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    model = load_model(model_path or config_path('paper_table1.yaml'))
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    truth = brute_force(model.P, model.r)
    names = [format_strategy(f) for f, _ in truth.table]
    values = [v for _, v in truth.table]
    history = run_experiment(model, seed)
    q = np.arange(1, len(history) + 1)

    # Fig. 1: mean payoffs of all strategies.
    _write_csv(out / 'fig1_mean_payoffs.csv', ['strategy', 'mean_payoff'],
               zip(names, values))
    fig, ax = plt.subplots(figsize=(6, 4))
    colors = ['tab:green' if tuple(f) == tuple(truth.strategy) else 'tab:gray'
              for f, _ in truth.table]
    bars = ax.bar(names, values, color=colors)
    ax.bar_label(bars, fmt='%.2f')
    ax.set_ylim(0, max(values) * 1.12)  # room for the optimum's label above its bar
    ax.set_xlabel('strategy (decision in state 1, state 2)')
    ax.set_ylabel('steady-state mean payoff per step V')
    ax.set_title('Fig. 1: mean payoffs of the pure strategies (optimum in green)')
    fig.tight_layout()
    fig.savefig(out / 'fig1_mean_payoffs.png', dpi=120)
    plt.close(fig)

    # Fig. 2: the independent probabilities P[k, i, j=1].
    pairs = [(k, i) for k in range(model.K) for i in range(model.m)]
    rows = [[n] + [h['P_hat'][k, i, 0] for k, i in pairs] for n, h in zip(q, history)]
    _write_csv(out / 'fig2_probabilities.csv',
               ['presentation'] + [f'P[k={k + 1},i={i + 1},j=1]' for k, i in pairs], rows)
    fig, ax = plt.subplots(figsize=(9, 4.5))
    for c, (k, i) in enumerate(pairs):
        color = f'C{c}'
        ax.plot(q, [h['P_hat'][k, i, 0] for h in history], color=color,
                label=f'k={k + 1}, i={i + 1}: estimate')
        ax.axhline(model.P[k, i, 0], color=color, ls='--', lw=1)
    ax.plot([], [], 'k--', lw=1, label='true value (Table 1)')
    ax.set_xlabel('presentation')
    ax.set_ylabel('P(next bump in state 1 | k, i)')
    ax.set_title('Fig. 2: convergence of the transition probability estimates')
    ax.legend(fontsize=8, loc='upper left', bbox_to_anchor=(1.01, 1.0))  # off the curves
    fig.tight_layout()
    fig.savefig(out / 'fig2_probabilities.png', dpi=120)
    plt.close(fig)

    # Fig. 3: payoff estimates r_hat[k, i].
    rows = [[n] + [h['r_hat'][k, i] for k, i in pairs] for n, h in zip(q, history)]
    _write_csv(out / 'fig3_payoffs.csv',
               ['presentation'] + [f'r[k={k + 1},i={i + 1}]' for k, i in pairs], rows)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for c, (k, i) in enumerate(pairs):
        color = f'C{c}'
        ax.plot(q, [h['r_hat'][k, i] for h in history], color=color,
                label=f'k={k + 1}, i={i + 1}: estimate')
        ax.axhline(model.r[k, i], color=color, ls='--', lw=1)
    ax.plot([], [], 'k--', lw=1, label='true value')
    ax.set_xlabel('presentation')
    ax.set_ylabel('expected one-step payoff r[k, i]')
    ax.set_title('Fig. 3: convergence of the payoff estimates')
    ax.legend(fontsize=8, ncol=2)
    fig.tight_layout()
    fig.savefig(out / 'fig3_payoffs.png', dpi=120)
    plt.close(fig)

    # Fig. 4: strategy chosen after each presentation.
    order = [tuple(f) for f in all_strategies(model.m, model.K)]
    chosen = [order.index(tuple(h['chosen'])) + 1 for h in history]
    demo = [order.index(tuple(h['demonstrated'])) + 1 if min(h['demonstrated']) >= 0
            else np.nan for h in history]
    _write_csv(out / 'fig4_strategies.csv',
               ['presentation', 'demonstrated', 'chosen', 'chosen_V_estimate'],
               [[n, names[d - 1] if d == d else '', names[c - 1], h['V_hat']]
                for n, d, c, h in zip(q, demo, chosen, history)])
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.scatter(q, demo, s=12, color='tab:gray', label='demonstrated by the operator')
    ax.step(q, chosen, where='post', color='tab:blue', label='chosen by the learner')
    best = order.index(tuple(truth.strategy)) + 1
    ax.axhline(best, color='tab:green', ls='--', lw=1,
               label=f'true optimum {format_strategy(truth.strategy)}')
    ax.set_yticks(range(1, len(order) + 1), names)
    ax.set_xlabel('presentation')
    ax.set_ylabel('strategy')
    ax.set_title('Fig. 4: direct-problem solution on the estimates')
    ax.legend(fontsize=8, loc='lower right')
    fig.tight_layout()
    fig.savefig(out / 'fig4_strategies.png', dpi=120)
    plt.close(fig)

    last = history[-1]
    stable = next((n for n in range(len(chosen))
                   if all(c == best for c in chosen[n:])), None)
    print(f'true optimum {format_strategy(truth.strategy)} with V = {truth.mean_payoff:.2f}')
    print(f'learned after {len(history)} presentations: '
          f'{format_strategy(last["chosen"])}, stable from presentation '
          f'{"never" if stable is None else stable + 1}')
    print('worst |r_hat - r| = %.3f, worst |P_hat - P| = %.3f' % (
        np.abs(last['r_hat'] - model.r).max(), np.abs(last['P_hat'] - model.P).max()))
    print(f'figures and CSVs in {out}/')
    return 0

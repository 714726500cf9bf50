"""Where learners land on Hawk–Dove (V = 2, C = 3): a convergence map of ε-greedy
Q-learning over its learning rate ρ (against the fixed point of its frozen-mix
response) and of stochastic fictitious play over its temperature τ (against the logit
QRE), both against the mixed ESS at 2/3 hawks (docs/pipeline.md §5)."""

from __future__ import annotations

from pathlib import Path

from lctgames.figures.map_plots import plot_landing
from lctgames.figures.plotting import PAGE_WIDTH, save_figure
from lctgames.games.examples import hawk_dove
from lctgames.learning.convergence_map import run_map

FIGURES = {
    "convergence_map": "where learners land on Hawk-Dove (V = 2, C = 3): (a) ε-greedy "
    "Q-learning over its learning rate ρ against the fixed point of its frozen-mix response, "
    "(b) stochastic fictitious play over its temperature τ against the logit QRE, both "
    "against the mixed ESS; landing points with 95% t-intervals over replicates, "
    "predictions with their 95% CI (Monte Carlo)",
}


def make(out_dir: Path, quick: bool = False) -> list[Path]:
    import matplotlib.pyplot as plt

    if quick:
        rho, tau = "rho=0.1:0.8:3:log", "temperature=0.05:1:3:log"
        agents, replicates, workers = 200, 2, 0
    else:
        rho, tau = "rho=0.005:0.8:8:log", "temperature=0.02:2:6:log"
        agents, replicates, workers = 2000, 4, None
    game = hawk_dove(2, 3)
    q = run_map(game, "q", [rho], seed=13, agents=agents, replicates=replicates, workers=workers)
    sfp = run_map(
        game, "sfp", [tau], seed=13, agents=agents, replicates=replicates, workers=workers
    )
    fig, axes = plt.subplots(1, 2, figsize=(PAGE_WIDTH, 3.9), sharey=True, layout="constrained")
    plot_landing(axes[0], q, "hawk")
    axes[0].set_title(
        f"(a) ε-greedy Q-learning (β = 0.1, γ = 1), {agents} agents:\n"
        "stale estimates hold it below the ESS until ρ → 0"
    )
    plot_landing(axes[1], sfp, "hawk")
    axes[1].set_title(
        f"(b) stochastic fictitious play, {agents} agents:\nlands on the logit QRE, not on the ESS"
    )
    axes[1].set_ylabel("")
    return save_figure(fig, out_dir, "convergence_map")

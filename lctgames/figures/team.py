"""Selfish against team and aligned EI (issue 17): a social dilemma in the stationary world
of its game, and team output of the selectors side by side in the maze and in foraging.

``team__dilemma``
    Share of robots yielding per round (mean over seeds, 95% band) for selfish EI, the
    team reward and the aligned reward (oracle and estimated partner term), on a
    Prisoner's-Dilemma-like −EI game
    (:data:`lctgames.experiments.team.SOCIAL_DILEMMA`): selfish EI settles on the
    equilibrium, the others on the team optimum.
``team__output``
    Team output (goals reached, pucks delivered) per selector with 95% intervals over the
    trials, one panel per world; marks: references (RND, fixed methods) grey, selfish EI
    blue, team reward orange, aligned green, estimated variants hollow.
``team__ei_vs_output``
    The same runs: the team's coordination overhead against its output.  Lower overhead
    is not more output: where EI and output disagree, a reward aligned with team EI
    cannot recover output.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from lctgames.core.numeric import t_half_width
from lctgames.events.ei import summarize
from lctgames.experiments.team import (
    OUTPUT,
    SOCIAL_DILEMMA,
    compare_selectors,
    pairwise_world,
)
from lctgames.figures.plotting import PAGE_WIDTH, save_figure, selector_label
from lctgames.sim.foraging import ForagingConfig
from lctgames.sim.maze import MazeConfig
from lctgames.sim.pair_rewards import TeamReward
from lctgames.sim.selectors import EISelector

_GROUP_COLOR = {"ref": "0.55", "selfish": "#0072B2", "team": "#E69F00", "aligned": "#009E73"}


def _group(label: str) -> str:
    head = label.split(":")[0].split("[")[0]
    if head.endswith("-team"):
        return "team"
    if head == "aei" or head.endswith("-aei"):
        return "aligned"
    if head in ("ei", "ssl", "msl1", "msl2"):
        return "selfish"
    return "ref"


def _xerr(s, lo: float = 0.0, hi: float = np.inf):
    """Error bar half-widths of a 95% interval (None when it is undefined), clipped to
    the quantity's range [lo, hi]: the Student-t interval of a few trials can reach
    past a bound no trial can (negative goals, an overhead below 0 % or above 100 %)."""
    if not np.isfinite(s.ci_low):
        return None
    low, high = max(s.ci_low, lo), min(s.ci_high, hi)
    return [[max(s.mean - low, 0.0)], [max(high - s.mean, 0.0)]]


def _dilemma(out_dir: Path, quick: bool) -> list[Path]:
    import matplotlib.pyplot as plt

    rounds, seeds = (150, 3) if quick else (400, 20)
    specs = [("ei", None)] + [
        (name, TeamReward(kind, partner))
        for name, kind, partner in (
            ("ei-team", "team", "oracle"),
            ("aei", "aligned", "oracle"),
            ("aei:est", "aligned", "estimated"),
        )
    ]
    fig, axes = plt.subplots(1, 2, figsize=(PAGE_WIDTH, 2.3))
    for name, reward in specs:
        spec = EISelector("ssl", 0.0, beta=0.1, rho=0.2, reward=reward)
        runs = [
            pairwise_world(spec, SOCIAL_DILEMMA, ("yield", "push"), rounds=rounds, seed=[5, s])
            for s in range(seeds)
        ]
        color = _GROUP_COLOR[_group(name)]
        ls = "--" if name.endswith(":est") else "-"
        for ax, series in zip(
            axes, ([r.shares[:, 0] for r in runs], [r.team_ei for r in runs]), strict=True
        ):
            y = np.array(series)
            m = y.mean(axis=0)
            ax.plot(np.arange(rounds), m, color=color, ls=ls, lw=1.2, label=name)
            if seeds > 1:
                half = t_half_width(y.std(axis=0, ddof=1), seeds)  # Student t: few seeds
                low, high = m - half, m + half
                if ax is axes[0]:  # a share: its band clipped to [0, 1], where shares lie
                    low, high = np.clip(low, 0, 1), np.clip(high, 0, 1)
                ax.fill_between(np.arange(rounds), low, high, color=color, alpha=0.2)
    axes[0].set_ylabel("share yielding")
    axes[0].set_ylim(0, 1.02)
    axes[1].set_ylabel("team EI per conflict")
    axes[1].axhline(0.3, color="0.6", lw=0.8, ls=":", label="team optimum (EI 0.3)")
    axes[1].axhline(0.7, color="0.3", lw=0.8, ls="-.", label="equilibrium (EI 0.7)")
    for ax in axes:
        ax.set_xlabel("round")
    axes[0].set_title("method mix", fontsize=7)
    axes[1].set_title("team EI", fontsize=7)
    handles, labels = axes[0].get_legend_handles_labels()
    h1, l1 = axes[1].get_legend_handles_labels()
    n = len(specs)
    fig.legend(
        handles + h1[n:],
        [*labels, *l1[n:]],
        loc="lower center",
        ncol=6,
        fontsize=6,
        frameon=False,
        title=f"20 robots, mean and 95% CI over {seeds} seeds",
        title_fontsize=6,
    )
    fig.tight_layout(rect=(0, 0.13, 1, 1))
    return save_figure(fig, out_dir, "team__dilemma")


def _worlds(quick: bool):
    if quick:
        return [
            ("maze", "maze two, 8 agents", MazeConfig("two", 8, 200), 4),
            ("forage", "foraging, 8 robots", ForagingConfig(n_agents=8, minutes=1.0), 3),
        ]
    return [
        ("maze", "maze two, 16 agents", MazeConfig("two", 16, 1000), 40),
        ("maze", "maze five, 12 agents", MazeConfig("five", 12, 1000), 40),
        ("forage", "foraging, 10 robots", ForagingConfig(n_agents=10, minutes=20.0), 16),
        ("forage", "foraging, 30 robots", ForagingConfig(n_agents=30, minutes=20.0), 16),
    ]


SELECTORS = {
    "maze": ("rnd", "back:3", "ssl", "ei-team", "aei", "aei:est", "msl1", "msl1-aei"),
    "forage": ("rnd", "noise", "repel", "ei", "ei-team", "aei", "aei:est"),
}


def outcomes(quick: bool) -> list[tuple[str, str, list]]:
    """``(simulator, title, [SelectorOutcome per selector])`` per world of :func:`_worlds`
    (:func:`lctgames.experiments.team.compare_selectors`)."""
    results = []
    for sim, title, cfg, trials in _worlds(quick):
        sels = SELECTORS[sim][:5] if quick else SELECTORS[sim]
        results.append((sim, title, compare_selectors(sim, cfg, sels, trials=trials, seed=11)))
    return results


def _estimated(results) -> bool:
    """Whether any selector of the runs is an estimated variant (drawn hollow)."""
    return any(o.selector.endswith(":est") for _, _, res in results for o in res)


def _group_legend(fig, hollow: bool) -> None:
    from matplotlib.lines import Line2D

    names = (("ref", "RND / fixed methods"), ("selfish", "selfish EI"), ("team", "team reward"),
             ("aligned", "aligned reward"))  # fmt: skip
    handles = [Line2D([], [], marker="o", ls="", color=_GROUP_COLOR[g], label=t) for g, t in names]
    if hollow:  # only a marker the panels draw
        handles.append(
            Line2D([], [], marker="o", ls="", color="0.3", mfc="white", label="partner estimated")
        )
    fig.legend(
        handles=handles, loc="lower center", ncol=5, fontsize=6, frameon=False,
        title="mean and 95% CI over the trials (clipped at 0)", title_fontsize=6,
    )  # fmt: skip
    fig.tight_layout(rect=(0, 0.12, 1, 1))


def output_figure(results):
    """Team output per selector, one panel per world, with 95% intervals."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(results), figsize=(PAGE_WIDTH, 2.6), squeeze=False)
    for ax, (sim, title, res) in zip(axes[0], results, strict=True):
        y = np.arange(len(res))[::-1]
        for yi, o in zip(y, res, strict=True):
            s = summarize(o.output)
            c = _GROUP_COLOR[_group(o.selector)]
            face = "white" if o.selector.endswith(":est") else c
            ax.errorbar(s.mean, yi, xerr=_xerr(s), fmt="o", color=c, mfc=face, ms=4, capsize=2)
        ax.set_yticks(y, [selector_name(o.selector) for o in res], fontsize=6)
        ax.set_xlabel(OUTPUT[sim][1])
        ax.set_title(f"{title}, {res[0].output.size} trials", fontsize=7)
    _group_legend(fig, _estimated(results))
    return fig


#: Readable names and markers of the selectors in the overhead figure (colour: the group).
NAMES = {
    "rnd": (selector_label("rnd"), "o"),
    "back:3": (selector_label("back:3"), "s"),
    "noise": (selector_label("noise"), "^"),
    "repel": (selector_label("repel"), "D"),
    "ssl": ("selfish EI (single-state)", "o"),
    "ei": ("selfish EI (single-state)", "o"),
    "msl1": ("selfish EI (multi-state MSL1)", "s"),
    "ei-team": ("team reward", "o"),
    "aei": ("aligned reward", "o"),
    "aei:est": ("aligned reward, partner estimated", "o"),
    "msl1-aei": ("aligned reward (MSL1)", "s"),
}


def selector_name(code: str) -> str:
    """A selector's name in these figures (:data:`NAMES`, else the shared label)."""
    return NAMES[code][0] if code in NAMES else selector_label(code)


def overhead_figure(results: list[tuple[str, str, list]]):
    """The same runs: the team's coordination overhead against its output, one panel per
    world, every selector a marker of its own (named in the legend, no labels on the
    data), and Spearman's rank correlation of the selectors' means in each title."""
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    from scipy.stats import spearmanr  # scipy.stats: about 0.5 s to import, used here only

    k = len(results)
    cols = 2 if k > 2 else k
    rows = -(-k // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(PAGE_WIDTH, 2.3 * rows + 0.9), squeeze=False)
    handles: dict[str, Line2D] = {}
    groups: dict[str, str] = {}
    for ax, (sim, title, res) in zip(axes.flat, results, strict=True):
        xs, ys = [], []
        for o in res:
            s, v = summarize(o.output), summarize(100 * o.overhead)  # output >= 0, 0-100 %
            c = _GROUP_COLOR[_group(o.selector)]
            name, marker = NAMES.get(o.selector, (o.selector, "o"))
            face = "white" if o.selector.endswith(":est") else c
            ax.errorbar(
                v.mean, s.mean, xerr=_xerr(v, 0, 100), yerr=_xerr(s), fmt=marker, color=c, mfc=face,
                ms=4.5, capsize=1.5, elinewidth=0.7, label=name,
            )  # fmt: skip
            handles.setdefault(name, Line2D([], [], marker=marker, ls="", color=c, mfc=face))
            groups[name] = _group(o.selector)
            xs.append(v.mean)
            ys.append(s.mean)
        rho = spearmanr(xs, ys).statistic if len(res) > 2 else float("nan")
        ax.set_title(
            f"{title}, {res[0].output.size} trials\nSpearman r (overhead, output) over "
            f"{len(res)} selectors: {rho:+.2f}",
            fontsize=7,
        )
        ax.set_xlabel("coordination overhead (% of robot time)")
        ax.set_ylabel(OUTPUT[sim][1])
    for ax in list(axes.flat)[k:]:
        ax.remove()
    fig.tight_layout(rect=(0, 0.16 if rows > 1 else 0.24, 1, 1))
    order = list(_GROUP_COLOR)  # references, selfish, team, aligned
    names = sorted(handles, key=lambda n: order.index(groups[n]))
    hollow = ", hollow: partner estimated" if _estimated(results) else ""
    fig.legend(
        [handles[n] for n in names], names, loc="lower center", ncol=3, fontsize=6,
        title="grey: references, blue: selfish EI, orange: team reward, green: aligned "
        f"reward{hollow}\nmean and 95% CI (Student t) over the trials, both axes, clipped "
        "to the possible range",
        title_fontsize=6,
    )  # fmt: skip
    return fig


def make(out_dir: Path, quick: bool = False) -> list[Path]:
    paths = _dilemma(out_dir, quick)
    results = outcomes(quick)
    paths += save_figure(output_figure(results), out_dir, "team__output")
    paths += save_figure(overhead_figure(results), out_dir, "team__ei_vs_output")
    return paths


#: The figures of this family and what each shows (file stem -> caption).
FIGURES = {
    "team__dilemma": "a −EI social dilemma driven through the simulators' EI learner: share "
    "of robots yielding and team EI per round for selfish EI, the team reward and the "
    "aligned reward (oracle and estimated); mean and 95% CI over seeds",
    "team__output": "team output (goals, pucks) per selector in the maze and foraging: "
    "references, selfish EI, team and aligned rewards (estimated variants hollow); mean "
    "and 95% CI over the trials",
    "team__ei_vs_output": "the same runs: coordination overhead (share of robot time spent "
    "coordinating) against team output; mean and 95% CI over the trials",
}

__all__ = ["FIGURES", "SELECTORS", "make"]

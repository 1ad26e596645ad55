"""PNG plots: optimization history (paper Fig. 5) and the Pareto front."""

from __future__ import annotations

import itertools
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from . import scoring  # noqa: E402


def _trial_value(t, objectives: str) -> float:
    return sum(t.user_attrs.get(c.lower(), scoring.WORST) for c in objectives)


def history_axes(ax, trials, objectives: str, label: str | None = None, color=None) -> None:
    done = scoring.completed(trials)
    xs = list(range(1, len(done) + 1))
    ys = [_trial_value(t, objectives) for t in done]
    ok = [t.user_attrs.get("successes", 0) > 0 for t in done]
    ax.scatter([x for x, o in zip(xs, ok) if not o], [y for y, o in zip(ys, ok) if not o], s=8,
               alpha=0.35, color=color or "tab:gray", label=None if label else "trial")
    ax.scatter([x for x, o in zip(xs, ok) if o], [y for y, o in zip(ys, ok) if o], s=12,
               color=color or "tab:green", marker="^", label=None if label else "trial, >= 1 stood up")
    best, line = float("inf"), []
    for y in ys:
        best = min(best, y)
        line.append(best)
    ax.plot(xs, line, color=color or "tab:blue", label=label or "best so far")


def history(study, path: Path, objectives: str) -> list[Path]:
    path.parent.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(figsize=(7, 4))
    history_axes(ax, study.trials, objectives)
    ax.set_xlabel("trial")
    ax.set_ylabel(f"{'+'.join(objectives)} (sum of the objectives)")
    ax.set_title(study.study_name)
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return [path]


def pareto(study, path: Path, objectives: str) -> list[Path]:
    done = scoring.completed(study.trials)
    if not done:
        return []
    front = {t.number for t in study.best_trials}
    pairs = list(itertools.combinations(range(len(objectives)), 2))
    fig, axes = plt.subplots(1, len(pairs), figsize=(4 * len(pairs), 3.6), squeeze=False)
    for ax, (i, j) in zip(axes[0], pairs):
        rest = [t for t in done if t.number not in front]
        best = [t for t in done if t.number in front]
        ax.scatter([t.values[i] for t in rest], [t.values[j] for t in rest], s=8, alpha=0.35, color="tab:gray", label="trial")
        ax.scatter([t.values[i] for t in best], [t.values[j] for t in best], s=16, color="tab:red", label="Pareto front")
        ax.set_xlabel(objectives[i])
        ax.set_ylabel(objectives[j])
    axes[0][0].legend(fontsize=8)
    fig.suptitle(f"{study.study_name}: Pareto front")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return [path]

"""Beyond the thesis: every segmenter on the same five trials, and how their time grows.

Outputs (``figures/``):

* ``table6_1_benchmark.csv`` -- per trial and method: F1 at 0.5 s and 1 s, Hausdorff distance
  (s), covering, cuts found, any error; the human reference (Time2State's labelling scored
  against Zhou et al.'s) included.
* ``table6_2_benchmark_summary.csv`` -- the mean over the five trials per method.
* ``fig6_1_benchmark.png`` -- F1 at 1 s per trial and method, grouped by what the method is told.
* ``table6_3_times.csv`` / ``fig6_2_scaling.png`` -- wall time per trial, and time against
  sequence length (log-log). Measured times: registered with ``exact=False``.

The methods and their label-free rules are in :mod:`mocaplib.benchmark`.
"""

from __future__ import annotations


import numpy as np
import pandas as pd

from ..benchmark import METHODS, TRIALS, MethodRun, run_method
from ..cache import disk_cached
from ..data import load_trial
from ..evaluation import evaluate_trial
from ..features import joint_angles
from ..labels import load_labels
from ..outputs import output
from ..plotting import new_figure

__all__ = ["benchmark_runs", "table_6_1_benchmark", "table_6_2_summary", "figure_6_1_benchmark", "table_6_3_times",
           "scaling_runs", "figure_6_2_scaling", "HUMAN"]

#: Name of the human-reference row: a second labelling (Time2State) scored against Zhou et al.'s.
HUMAN = "human (Time2State vs Zhou)"

#: Sequence lengths of the scaling study (frames of 86_10, the longest mirrored trial), then
#: the five trials concatenated.
SCALING_LENGTHS = (1000, 2000, 4000, 7583)


@disk_cached
def benchmark_runs(trials: tuple[str, ...] = TRIALS) -> tuple[tuple[str, MethodRun], ...]:
    """``(trial, run)`` for every trial and method (cached: one run serves every output)."""
    runs = []
    for trial in trials:
        X = joint_angles(load_trial(trial))
        labels = load_labels(trial)
        for method in METHODS:
            runs.append((trial, run_method(method, X, len(labels.cuts), len(labels.behaviours))))
        human = load_labels(trial, "time2state").cuts
        runs.append((trial, MethodRun(method=HUMAN, cuts=human, seconds=0.0)))
    return tuple(runs)


def _told(name: str) -> str:
    if name == HUMAN:
        return "human"
    method = next(m for m in METHODS if m.name == name)
    return "told K" if method.told_k else "not told K"


@output("table6_1_benchmark.csv")
def table_6_1_benchmark() -> pd.DataFrame:
    """Scores of every method on every trial against the Zhou et al. labels."""
    rows = []
    for trial, run in benchmark_runs():
        report = evaluate_trial(trial, run.cuts, method=run.method)
        row = report.row()
        rows.append(
            {
                "trial": trial,
                "method": run.method,
                "told": _told(run.method),
                "n_true": row["n_true"],
                "n_found": row["n_found"],
                "f1@0.5s": round(row["f1@0.5s"], 4),
                "f1@1s": round(row["f1@1s"], 4),
                "hausdorff_s": round(report.hausdorff / load_trial(trial).fps, 3),
                "covering": round(report.covering, 4),
                "error": run.error,
            }
        )
    return pd.DataFrame(rows)


@output("table6_2_benchmark_summary.csv")
def table_6_2_summary() -> pd.DataFrame:
    """Mean of each score over the five trials, per method (the README's headline rows)."""
    table = table_6_1_benchmark()
    summary = (
        table.groupby(["told", "method"], sort=False)[["f1@0.5s", "f1@1s", "hausdorff_s", "covering", "n_found", "n_true"]]
        .mean()
        .round(3)
        .reset_index()
    )
    return summary


@output("fig6_1_benchmark.png")
def figure_6_1_benchmark():
    """F1 at 1 s per trial (points) and its mean (bars), methods grouped by what they are told."""
    table = table_6_1_benchmark()
    methods = list(dict.fromkeys(table["method"]))
    groups = [_told(m) for m in methods]
    colours = {"not told K": "tab:blue", "told K": "tab:orange", "human": "tab:green"}
    fig = new_figure(9, 4)
    ax = fig.add_subplot()
    for x, (method, group) in enumerate(zip(methods, groups)):
        scores = table.loc[table["method"] == method, "f1@1s"].to_numpy()
        ax.bar(x, scores.mean(), color=colours[group], alpha=0.5, label=group if group not in groups[:x] else None)
        ax.plot(np.full(scores.size, x) + np.linspace(-0.2, 0.2, scores.size), scores, "o", color="black", markersize=3)
    ax.set_xticks(range(len(methods)), methods, rotation=30, ha="right", fontsize=8)
    ax.set_ylabel("F1 of cuts at a 1 s margin")
    ax.set_ylim(0, 1.05)
    ax.set_title("Five CMU subject-86 trials against Zhou et al.'s labels (dots: trials; bars: mean)", fontsize=9)
    ax.legend(fontsize=8, frameon=False)
    return fig


@output("table6_3_times.csv", exact=False)
def table_6_3_times() -> pd.DataFrame:
    """Wall time (s) of every method on every trial (measured; varies between runs)."""
    rows = [{"trial": trial, "method": run.method, "seconds": round(run.seconds, 3)} for trial, run in benchmark_runs() if run.method != HUMAN]
    return pd.DataFrame(rows).pivot(index="method", columns="trial", values="seconds").reindex([m.name for m in METHODS]).reset_index()


@disk_cached
def scaling_runs() -> pd.DataFrame:
    """Wall time of every method against sequence length (prefixes of 86_10, then all five
    trials concatenated); methods told K get the number of labelled cuts inside the prefix."""
    longest = joint_angles(load_trial("86_10"))
    labels = load_labels("86_10")
    inputs = [(n, longest[:n], int(np.sum(labels.cuts < n)), len({s.label for s in labels.segments if s.first <= n})) for n in SCALING_LENGTHS]
    everything = np.vstack([joint_angles(load_trial(t)) for t in TRIALS])
    n_cuts = sum(len(load_labels(t).cuts) + 1 for t in TRIALS) - 1
    n_behaviours = len({s.label for t in TRIALS for s in load_labels(t).segments})
    inputs.append((everything.shape[0], everything, n_cuts, n_behaviours))
    rows = []
    for n, X, cuts, behaviours in inputs:
        for method in METHODS:
            run = run_method(method, X, max(cuts, 1), max(behaviours, 2))
            rows.append({"method": method.name, "n_frames": n, "seconds": run.seconds if not run.error else np.nan, "error": run.error})
    return pd.DataFrame(rows)


@output("fig6_2_scaling.png", exact=False)
def figure_6_2_scaling():
    """Time against sequence length, log-log, with slope-1 and slope-2 guides."""
    table = scaling_runs()
    fig = new_figure(7, 4.5)
    ax = fig.add_subplot()
    for method in [m.name for m in METHODS]:
        part = table[(table["method"] == method) & table["seconds"].notna()]
        ax.loglog(part["n_frames"], part["seconds"], "o-", label=method, markersize=4)
    n = np.array([1000, table["n_frames"].max()])
    base = table.loc[table["n_frames"] == 1000, "seconds"].median()
    ax.loglog(n, base * n / 1000, "k--", linewidth=0.8, label="linear")
    ax.loglog(n, base * (n / 1000) ** 2, "k:", linewidth=0.8, label="quadratic")
    ax.set_xlabel("frames")
    ax.set_ylabel("wall time (s)")
    ax.set_title("Time against length (86_10 prefixes; last point: five trials concatenated)", fontsize=9)
    ax.legend(fontsize=7, ncols=2, frameon=False)
    return fig


def findings() -> list[str]:
    """Plain statements computed from the summary table (the notebook prints them)."""
    summary = table_6_2_summary().set_index("method")
    table = table_6_1_benchmark()
    out = []
    for group in ("not told K", "told K"):
        part = summary[summary["told"] == group].sort_values("f1@1s", ascending=False)
        best = part.index[0]
        out.append(
            f"best {group}: {best}, mean F1 {part.loc[best, 'f1@0.5s']:.2f} at 0.5 s and {part.loc[best, 'f1@1s']:.2f} at 1 s, "
            f"covering {part.loc[best, 'covering']:.2f}"
        )
    human = summary.loc[HUMAN]
    out.append(f"two human labellings agree with F1 {human['f1@0.5s']:.2f} at 0.5 s and {human['f1@1s']:.2f} at 1 s: the ceiling for any method")
    text, listing = summary.loc["PCA (text)"], summary.loc["PCA (listing)"]
    out.append(
        f"the thesis's PCA: text variant F1 {text['f1@1s']:.2f} at 1 s with {text['n_found']:.1f} cuts per trial, "
        f"listing variant {listing['f1@1s']:.2f} with {listing['n_found']:.1f} (true: {text['n_true']:.1f})"
    )
    over = summary[summary["n_found"] > 2 * summary["n_true"]]
    if len(over):
        out.append("over-segmenting (more than twice the true number of cuts): " + ", ".join(f"{m} ({r['n_found']:.1f})" for m, r in over.iterrows()))
    failed = table[table["error"].fillna("") != ""]
    if len(failed):
        out.append("failed runs: " + "; ".join(f"{r.method} on {r.trial}: {r.error}" for r in failed.itertuples()))
    return out


def growth_summary() -> str:
    """Fitted log-log slope of time against length per method (1 = linear, 2 = quadratic)."""
    table = scaling_runs()
    lines = []
    for method in [m.name for m in METHODS]:
        part = table[(table["method"] == method) & table["seconds"].notna() & (table["seconds"] > 0)]
        if len(part) >= 2:
            slope = np.polyfit(np.log(part["n_frames"]), np.log(part["seconds"]), 1)[0]
            lines.append(f"{method:<20} slope {slope:4.2f} over {part['n_frames'].min()}-{part['n_frames'].max()} frames")
        skipped = table[(table["method"] == method) & (table["error"] != "")]
        for row in skipped.itertuples():
            lines.append(f"{method:<20} {row.n_frames} frames: {row.error}")
    return "\n".join(lines)

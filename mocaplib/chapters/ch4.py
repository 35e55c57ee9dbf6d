"""Chapter 4 (GMM segmentation): the figures and tables of the chapter, rebuilt from the data.

Outputs (``figures/``):

* ``fig4_2_pca_behaviours.png`` -- Figure 4.2: frames of two behaviours projected on their first
  two principal components, one colour per labelled behaviour: (a) the nearest labelled pair to
  the thesis's "forward jump and turn around" (86_01 jump and 86_09 look_around, see
  :data:`FIGURE_4_2A`), (b) walk and jump from 86_01 (frames 1-1150).
* ``fig4_3_gmm_clusters.png`` -- Figure 4.3: the frames of 86_01 coloured by GMM component
  (K = 4, seed 0), over time under the labelled segments and in the 2-D PCA plane.
* ``table4_1_motion_m.csv`` -- Table 4.1 side by side: the thesis's printed start/end/GMM
  columns, the human label cut, our nearest cut and the differences.
* ``table4_2_gmm_scores.csv`` -- scores on the five mirrored trials for K = the number of
  labelled behaviours, K by BIC, and the listing's loop (seed 0).
* ``table4_3_gmm_seed_spread.csv`` / ``fig4_4_gmm_seed_spread.png`` -- the same scores over
  10 seeds (K true and K by BIC).
* ``fig4_5_gmm_bic.png`` -- the BIC curves (seed 0).
* ``table4_4_gmm_changes_in_segments.csv`` -- label changes inside each labelled segment (K
  true, seed 0): where the spurious cuts are.

Features: the 56 non-root joint angles in degrees (:func:`mocaplib.joint_angles`), the thesis's
input, unscaled; the six constant columns of the CMU data are dropped (``constant_columns=
"drop"``), which does not change a diagonal-covariance fit's labels. Diagonal covariance, K-means
initialisation, ``reg_covar = 1e-6`` deg^2, ``n_init = 1``, seed 0 unless stated.
"""

from __future__ import annotations

import functools

import numpy as np
import pandas as pd
from sklearn.decomposition import PCA
from threadpoolctl import threadpool_limits

from .. import evaluation
from ..cache import disk_cached
from ..amc import CMU_FPS
from ..data import load_trial
from ..features import joint_angles
from ..labels import load_labels
from ..outputs import output
from ..plotting import label_colours, new_figure
from ..segmentation.gmm import DEFAULT_BIC_RANGE, GMMSegmentation, label_changes, merge_short_runs, segment_gmm

__all__ = [
    "TRIALS",
    "SEED",
    "SEEDS",
    "MARGINS",
    "SCORE_SETTINGS",
    "MERGE_SECONDS",
    "THESIS_TABLE_4_1",
    "FIGURE_4_2A",
    "FIGURE_4_2B",
    "features",
    "run_gmm",
    "cut_scores",
    "score_row",
    "figure_4_2_parts",
    "figure_4_2_pca_behaviours",
    "figure_4_3_gmm_clusters",
    "table_4_1_motion_m",
    "table_4_2_scores",
    "table_4_3_seed_spread",
    "figure_4_4_seed_spread",
    "figure_4_5_bic",
    "table_4_4_changes_in_segments",
]

#: The subject-86 trials with human labels that are mirrored offline.
TRIALS = ("86_01", "86_09", "86_10", "86_11", "86_14")
#: Seed of every single-run number; the spread uses :data:`SEEDS`.
SEED = 0
SEEDS = tuple(range(10))
#: Cut-matching margins (seconds) of the scores; frames = seconds * 120.
MARGINS = (0.5, 1.0)
#: Runs shorter than this (seconds) are merged for the "merged" columns (raw columns kept).
MERGE_SECONDS = 0.5
#: Rows of the score table: (how K is chosen, EM restarts n_init).
SCORE_SETTINGS = (("true", 1), ("true", 10), ("bic", 1), ("listing", 1))

#: Thesis Table 4.1 as printed (motion M = CMU 86_01): segment, start, end, GMM, behaviour.
#: The GMM column is the thesis's output; its listing records the first frame of the new
#: segment (``i+1``) and appends the last frame n = 4579, so the last row is not a cut.
THESIS_TABLE_4_1 = (
    (1, 1, 532, 523, "walk"),
    (2, 533, 1173, 1131, "jump"),
    (3, 1174, 1942, 1901, "walk"),
    (4, 1943, 2520, 2549, "punch"),
    (5, 2521, 3177, 3221, "walk"),
    (6, 3178, 4080, 4042, "kick"),
    (7, 4081, 4579, 4579, "punch"),
)

#: Figure 4.2(a): (trial, label, which occurrence). No mirrored trial has a label "turn" or
#: "forward jump" (``turn`` exists only in 86_03, not mirrored); the nearest pair is the jump of
#: 86_01 (frames 551-1150) and the look_around of 86_09 (frames 1021-2160), same subject/skeleton.
FIGURE_4_2A = (("86_01", "jump", 0), ("86_09", "look_around", 0))
#: Figure 4.2(b): walk and jump from 86_01, the first two segments (frames 1-550, 551-1150).
FIGURE_4_2B = (("86_01", "walk", 0), ("86_01", "jump", 0))

_COMPONENT_PALETTE = ("#1b9e77", "#d95f02", "#7570b3", "#e7298a", "#66a61e", "#e6ab02", "#a6761d", "#666666",
                      "#8dd3c7", "#fb8072", "#80b1d3", "#fdb462", "#b3de69", "#bc80bd")  # fmt: skip


@functools.lru_cache(maxsize=None)
def features(trial: str) -> np.ndarray:
    """The thesis's features of a trial: the 56 joint angles in degrees (read-only array)."""
    X = joint_angles(load_trial(trial))
    X.setflags(write=False)
    return X


@disk_cached
def run_gmm(trial: str, k: int | str = "true", seed: int = SEED, n_init: int = 1) -> GMMSegmentation:
    """GMM segmentation of a trial with the chapter's settings (stored: :mod:`mocaplib.cache`).

    ``k``: an int, ``"true"`` (the number of labelled behaviours of the trial), ``"bic"``
    (BIC over :data:`~mocaplib.segmentation.gmm.DEFAULT_BIC_RANGE`) or ``"listing"``.
    ``n_init``: EM restarts, the best log-likelihood kept.
    """
    if k == "true":
        k = len(load_labels(trial).behaviours)
    n_components = None if k == "bic" else k
    # One BLAS/OpenMP thread: the numbers then do not depend on the machine's core count, and
    # these many small fits are not faster with more threads (slower when the cores are busy).
    with threadpool_limits(limits=1):
        return segment_gmm(features(trial), n_components, random_state=seed, n_init=n_init, constant_columns="drop")


def cut_scores(truth: np.ndarray, cuts: np.ndarray) -> dict[str, float]:
    """Precision/recall/F1 at the margins of :data:`MARGINS` (:func:`mocaplib.evaluation.cut_score`:
    ruptures' rule, a found cut matches a true one if ``|found - true| < margin`` frames, strict,
    one-to-one)."""
    scores: dict[str, float] = {}
    for seconds in MARGINS:
        score = evaluation.cut_score(truth, cuts, seconds * CMU_FPS)
        tag = f"{seconds:g}s"
        scores[f"precision_{tag}"] = score.precision
        scores[f"recall_{tag}"] = score.recall
        scores[f"f1_{tag}"] = score.f1
    return scores


def _segment_frames(trial: str, label: str, occurrence: int) -> tuple[int, int]:
    segments = [s for s in load_labels(trial).segments if s.label == label]
    segment = segments[occurrence]
    return segment.first, segment.last


def _pca2(X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Projection on the first two principal components (centred, unscaled) and their shares."""
    pca = PCA(n_components=2, svd_solver="full").fit(X)
    return pca.transform(X), pca.explained_variance_ratio_


def _pca_panel(ax, parts, title):
    X = np.vstack([features(t)[a - 1 : b] for t, _, a, b in parts])
    Y, share = _pca2(X)
    colours = label_colours([label for _, label, _, _ in parts] if len({p[1] for p in parts}) > 1 else ["x"])
    start = 0
    for trial, label, a, b in parts:
        n = b - a + 1
        ax.scatter(Y[start : start + n, 0], Y[start : start + n, 1], s=3, alpha=0.6, color=colours[label],
                   label=f"{label} ({trial}, frames {a}-{b})", linewidths=0)  # fmt: skip
        start += n
    ax.set_xlabel(f"PC 1 ({100 * share[0]:.0f}% of variance)", fontsize=8)
    ax.set_ylabel(f"PC 2 ({100 * share[1]:.0f}%)", fontsize=8)
    ax.tick_params(labelsize=7)
    ax.legend(fontsize=7, markerscale=3, frameon=False, loc="best")
    ax.set_title(title, fontsize=9)


def figure_4_2_parts(which: str) -> list[tuple[str, str, int, int]]:
    """(trial, label, first, last) of the segments shown in Figure 4.2 panel ``"a"`` or ``"b"``."""
    spec = FIGURE_4_2A if which == "a" else FIGURE_4_2B
    return [(t, label, *_segment_frames(t, label, k)) for t, label, k in spec]


@output("fig4_2_pca_behaviours.png")
def figure_4_2_pca_behaviours():
    """Figure 4.2: two behaviours' frames on their first two principal components (PCA fitted on
    the frames shown, joint angles in degrees, centred, unscaled)."""
    fig = new_figure(10, 4.3)
    axes = fig.subplots(1, 2)
    _pca_panel(axes[0], figure_4_2_parts("a"), "(a) nearest labelled pair to 'forward jump and turn around'")
    _pca_panel(axes[1], figure_4_2_parts("b"), "(b) jump and walk (86_01)")
    return fig


@output("fig4_3_gmm_clusters.png")
def figure_4_3_gmm_clusters(trial: str = "86_01", seed: int = SEED):
    """Figure 4.3: frames coloured by GMM component (K = number of labelled behaviours), over
    time under the labelled segments, and in the 2-D PCA plane beside the labelled behaviours."""
    labels = load_labels(trial)
    result = run_gmm(trial, "true", seed)
    fig = new_figure(11, 6.5)
    grid = fig.add_gridspec(2, 2, height_ratios=(1, 2.6))
    strip = fig.add_subplot(grid[0, :])
    behaviour_colours = label_colours(labels.behaviours)
    for segment in labels.segments:
        strip.barh(1, segment.n_frames, left=segment.first - 0.5, height=0.8, color=behaviour_colours[segment.label])
        strip.text((segment.first + segment.last) / 2, 1, segment.label, ha="center", va="center", fontsize=7)
    runs = np.concatenate([[0], result.raw_cuts, [result.n_frames]])
    for a, b in zip(runs[:-1], runs[1:]):
        strip.barh(0, b - a, left=a + 0.5, height=0.8, color=_COMPONENT_PALETTE[result.labels[a] % len(_COMPONENT_PALETTE)])
    for cut in labels.cuts:
        strip.axvline(cut + 0.5, color="black", linewidth=0.8, linestyle=":")
    strip.set_yticks([0, 1], [f"GMM component\n(K={result.n_components}, {result.n_raw_cuts} changes)", "human labels"], fontsize=8)
    strip.set_xlim(0.5, result.n_frames + 0.5)
    strip.set_xlabel("frame (120 fps); dotted: human cuts", fontsize=8)
    strip.tick_params(labelsize=7)
    strip.set_title(f"CMU {trial}: GMM (diagonal covariance, seed {seed}) on the joint angles "
                    f"({result.columns.size} non-constant of {features(trial).shape[1]})", fontsize=9)

    Y, share = _pca2(features(trial))
    left = fig.add_subplot(grid[1, 0])
    right = fig.add_subplot(grid[1, 1], sharex=left, sharey=left)
    frame_labels = labels.frame_labels()
    for label in labels.behaviours:
        mask = frame_labels == label
        left.scatter(Y[mask, 0], Y[mask, 1], s=2, alpha=0.5, color=behaviour_colours[label], label=label, linewidths=0)
    for k in range(result.n_components):
        mask = result.labels == k
        right.scatter(Y[mask, 0], Y[mask, 1], s=2, alpha=0.5, color=_COMPONENT_PALETTE[k % len(_COMPONENT_PALETTE)],
                      label=f"component {k} ({int(mask.sum())} frames)", linewidths=0)  # fmt: skip
    for ax, title in ((left, "labelled behaviour"), (right, "GMM component")):
        ax.set_xlabel(f"PC 1 ({100 * share[0]:.0f}%)", fontsize=8)
        ax.set_ylabel(f"PC 2 ({100 * share[1]:.0f}%)", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.legend(fontsize=7, markerscale=4, frameon=False)
        ax.set_title(f"{trial} frames on PCs 1-2, by {title}", fontsize=9)
    return fig


def _nearest(cuts: np.ndarray, target: int) -> int | None:
    if cuts.size == 0:
        return None
    return int(cuts[np.argmin(np.abs(cuts - target))])


@output("table4_1_motion_m.csv")
def table_4_1_motion_m(seed: int = SEED) -> pd.DataFrame:
    """Table 4.1 side by side: thesis start/end/GMM (printed), human label cut, ours (K = 4).

    ``ours`` is our raw GMM cut (K = 4, ``seed``, ``n_init = 1``) nearest to the human cut of the
    row (1-based last frame of the segment), ``other_changes`` the number of our raw cuts that
    are nearest to no human cut and lie inside that human segment; ``ours_n_init10`` the same for the best of 10 EM starts. The
    thesis's GMM column is printed as its listing records it (first frame of the new segment,
    i.e. our convention plus one; a one-frame shift we leave in the differences). The last row's
    "cut" is the end of the motion in every column.
    """
    trial = "86_01"
    labels = load_labels(trial)
    result = run_gmm(trial, "true", seed)
    best = run_gmm(trial, "true", seed, 10)
    cuts = result.raw_cuts
    matched = {_nearest(cuts, c) for c in labels.cuts}
    unmatched = np.array([c for c in cuts if c not in matched], dtype=int)
    rows = []
    for (segment, start, end, gmm, behaviour), human in zip(THESIS_TABLE_4_1, labels.segments):
        last_row = segment == len(THESIS_TABLE_4_1)
        ours = result.n_frames if last_row else _nearest(cuts, human.last)
        best10 = result.n_frames if last_row else _nearest(best.raw_cuts, human.last)
        other = int(((unmatched >= human.first) & (unmatched <= human.last)).sum())
        rows.append(
            {
                "segment": segment,
                "behaviour": behaviour,
                "thesis_start": start,
                "thesis_end": end,
                "thesis_gmm": gmm,
                "thesis_gmm_minus_end": gmm - end,
                "human_label": human.label,
                "human_cut": human.last,
                "thesis_gmm_minus_human": gmm - human.last,
                "ours": ours,
                "ours_minus_human": None if ours is None else ours - human.last,
                "ours_minus_thesis_gmm": None if ours is None else ours - gmm,
                "other_changes": other,
                "ours_n_init10": best10,
                "ours_n_init10_minus_human": None if best10 is None else best10 - human.last,
            }
        )
    frame = pd.DataFrame(rows)
    for column in ("ours", "ours_minus_human", "ours_minus_thesis_gmm", "ours_n_init10", "ours_n_init10_minus_human"):
        frame[column] = frame[column].astype("Int64")
    return frame


def score_row(trial: str, result: GMMSegmentation) -> dict:
    """One row of the score tables: counts, cut scores, frame accuracy, ARI, merged variant."""
    labels = load_labels(trial)
    row = {
        "trial": trial,
        "n_behaviours": len(labels.behaviours),
        "n_true_cuts": int(labels.cuts.size),
        "K": result.n_components,
        "n_label_changes": result.n_raw_cuts,
    }
    # The listing returns the cuts accumulated over every K it fitted: score those (once each).
    found = np.unique(result.listing_cuts) if result.selection == "listing" else result.raw_cuts
    row["n_cuts_scored"] = int(found.size)
    row.update({k: round(v, 4) for k, v in cut_scores(labels.cuts, found).items()})
    truth = labels.frame_classes()
    row["frame_accuracy"] = round(evaluation.frame_accuracy(truth, result.labels), 4)
    row["adjusted_rand"] = round(evaluation.adjusted_rand(truth, result.labels), 4)
    merged = label_changes(merge_short_runs(result.labels, int(round(MERGE_SECONDS * CMU_FPS))))
    tag = f"merged_{MERGE_SECONDS:g}s"
    row[f"n_cuts_{tag}"] = int(merged.size)
    row.update({f"{k}_{tag}": round(v, 4) for k, v in cut_scores(labels.cuts, merged).items() if k.startswith("f1")})
    row["log_likelihood"] = round(result.lower_bound, 3)
    return row


@output("table4_2_gmm_scores.csv")
def table_4_2_scores(seed: int = SEED) -> pd.DataFrame:
    """Scores of the raw GMM cuts against the human cuts on :data:`TRIALS` (one seed).

    ``k_choice``: ``true`` (K = number of labelled behaviours), ``bic`` (BIC over K = 2..12),
    ``listing`` (the Appendix C loop, 5 EM iterations); ``n_init``: EM restarts (best
    log-likelihood kept). Every label change counts as a cut (``n_label_changes`` =
    ``n_cuts_scored``), except for ``listing``, whose output is the union of the changes of every
    K it fitted (``n_cuts_scored``; ``n_label_changes`` is that of its last K). ``frame_accuracy``
    (Hungarian matching) and ``adjusted_rand`` compare the GMM components with the labelled
    behaviours frame by frame; the ``merged`` columns score the cuts after runs shorter than
    :data:`MERGE_SECONDS` are merged (:func:`~mocaplib.segmentation.gmm.merge_short_runs`; for
    ``listing``, of its last K's labels).
    ``log_likelihood``: mean per-frame log-likelihood of the fit.
    """
    rows = []
    for k_choice, n_init in SCORE_SETTINGS:
        for trial in TRIALS:
            result = run_gmm(trial, k_choice, seed, n_init)
            rows.append({"k_choice": k_choice, "n_init": n_init, **score_row(trial, result)})
    return pd.DataFrame(rows)


@output("table4_3_gmm_seed_spread.csv")
def table_4_3_seed_spread(seeds: tuple[int, ...] = SEEDS) -> pd.DataFrame:
    """:func:`table_4_2_scores` for K true and K by BIC, once per seed."""
    rows = []
    for k_choice in ("true", "bic"):
        for trial in TRIALS:
            for seed in seeds:
                rows.append({"k_choice": k_choice, "seed": seed, **score_row(trial, run_gmm(trial, k_choice, seed))})
    return pd.DataFrame(rows)


@output("fig4_4_gmm_seed_spread.png")
def figure_4_4_seed_spread():
    """F1 (0.5 s and 1 s) and number of label changes over 10 seeds, per trial and K choice."""
    table = table_4_3_seed_spread()
    fig = new_figure(11, 3.8)
    axes = fig.subplots(1, 3)
    offsets = {"true": -0.15, "bic": 0.15}
    colours = {"true": "tab:blue", "bic": "tab:orange"}
    names = {"true": "K = number of behaviours", "bic": "K by BIC (2-12)"}
    for ax, column, title in zip(axes, ("f1_0.5s", "f1_1s", "n_label_changes"),
                                 ("F1, margin 0.5 s", "F1, margin 1 s", "label changes (log scale)")):  # fmt: skip
        for k_choice in ("true", "bic"):
            for x, trial in enumerate(TRIALS):
                values = table.loc[(table.k_choice == k_choice) & (table.trial == trial), column].to_numpy(float)
                jitter = np.linspace(-0.06, 0.06, values.size)
                ax.scatter(x + offsets[k_choice] + jitter, values, s=10, color=colours[k_choice], alpha=0.7,
                           label=names[k_choice] if x == 0 else None, linewidths=0)  # fmt: skip
                ax.plot([x + offsets[k_choice] - 0.1, x + offsets[k_choice] + 0.1], [np.median(values)] * 2,
                        color=colours[k_choice], linewidth=1.5)  # fmt: skip
        if column == "n_label_changes":
            ax.set_yscale("log")
            for x, trial in enumerate(TRIALS):
                n_true = int(load_labels(trial).cuts.size)
                ax.plot([x - 0.3, x + 0.3], [n_true, n_true], color="black", linewidth=1, linestyle=":")
        else:
            ax.set_ylim(-0.03, 1.03)
        ax.set_xticks(range(len(TRIALS)), TRIALS, fontsize=7)
        ax.tick_params(labelsize=7)
        ax.set_title(title, fontsize=9)
    axes[0].legend(fontsize=7, frameon=False, loc="upper right")
    axes[2].set_ylabel("dotted: human cuts", fontsize=7)
    fig.suptitle(f"GMM over {len(SEEDS)} seeds (points; bar = median), raw cuts against human labels", fontsize=9)
    return fig


@output("fig4_5_gmm_bic.png")
def figure_4_5_bic(seed: int = SEED):
    """BIC against K (seed 0) per trial, relative to its value at K = 2, per frame."""
    fig = new_figure(6, 3.8)
    ax = fig.add_subplot()
    for trial in TRIALS:
        result = run_gmm(trial, "bic", seed)
        n_true = len(load_labels(trial).behaviours)
        relative = (result.bic - result.bic[0]) / result.n_frames
        (line,) = ax.plot(result.candidates, relative, marker="o", markersize=3, label=trial)
        ax.plot([n_true], [relative[list(result.candidates).index(n_true)]], marker="s", markersize=7,
                markerfacecolor="none", color=line.get_color())  # fmt: skip
    ax.set_xlabel("K (number of components)", fontsize=8)
    ax.set_ylabel("(BIC(K) - BIC(2)) / frames", fontsize=8)
    ax.set_xticks(range(DEFAULT_BIC_RANGE[0], DEFAULT_BIC_RANGE[1] + 1))
    ax.tick_params(labelsize=7)
    ax.legend(fontsize=7, frameon=False)
    ax.set_title("BIC of the GMM on the joint angles (square: K = number of behaviours)", fontsize=9)
    return fig


@output("table4_4_gmm_changes_in_segments.csv")
def table_4_4_changes_in_segments(seed: int = SEED, margin_seconds: float = 1.0) -> pd.DataFrame:
    """Per labelled segment (K true, one seed): raw label changes inside the segment farther than
    ``margin_seconds`` from its ends (spurious changes), and how many components it uses."""
    margin = int(round(margin_seconds * CMU_FPS))
    rows = []
    for trial in TRIALS:
        labels = load_labels(trial)
        result = run_gmm(trial, "true", seed)
        cuts = result.raw_cuts
        for number, segment in enumerate(labels.segments, start=1):
            inner = cuts[(cuts >= segment.first - 1 + margin) & (cuts <= segment.last - margin)]
            frames = result.labels[segment.first - 1 : segment.last]
            counts = np.bincount(frames, minlength=result.n_components)
            rows.append(
                {
                    "trial": trial,
                    "segment": number,
                    "label": segment.label,
                    "first": segment.first,
                    "last": segment.last,
                    "inner_changes": int(inner.size),
                    "components_used": int((counts > 0).sum()),
                    "main_component": int(np.argmax(counts)),
                    "main_share": round(float(counts.max() / counts.sum()), 3),
                }
            )
    return pd.DataFrame(rows)

"""The impact part of the report (``seatfit impact`` results); pure: store trees in,
blocks and figures out.

From ``/impacts`` (each participant's mean curve and ±2 SD corridor) and
``/impact_fits`` (every law's simulated curve per participant, the comparison and the
correlations; layout in :mod:`seatfit.stages.records`):

* the model comparison: mean ± SD across participants of the five errors, per law;
* the strongest Pearson correlations of the errors with participant characteristics;
* force against time: every participant (none left out), in figures of
  :data:`PANELS` panels (4 × 3), each panel the corridor, the mean curve and every
  law's curve. Small multiples keep the HTML small (about 0.2 MB of SVG per 12
  participants with five laws) while showing every participant.

SVG lines carry ids: ``mean-<participant>`` and ``<law>-<participant>`` (law as
:func:`~seatfit.report.blocks.slug` makes it), the band ``corridor-<participant>``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import matplotlib
import numpy as np
from matplotlib.ticker import MaxNLocator

from ..impact.metrics import METRICS, top_correlations
from . import figures
from .blocks import Heading, Paragraph, slug
from .tables import Table, fmt

PANELS = 12                      # participants per figure
COLUMNS = 4
N_CORRELATIONS = 10
# small multiples: no grid, one font named (each SVG text otherwise lists ten families)
PANEL_STYLE = {**figures.STYLE, "axes.grid": False, "font.sans-serif": ["DejaVu Sans"]}
LAW_COLOURS = ("#d62728", "#1f77b4", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2",
               "#17becf", "#bcbd22", "#7f7f7f")


@dataclass(frozen=True)
class ImpactTrees:
    """What the report needs from an impact store: the trees of /impacts and /impact_fits."""

    impacts: Mapping
    fits: Mapping | None = None


def _laws(fits: Mapping) -> list[str]:
    attrs = fits.get("_attrs", {})
    named = [s for s in str(attrs.get("laws", "")).split(",") if s]
    return named or sorted(k for k in fits if k not in ("_attrs", "comparison", "correlations"))


def comparison_table(fits: Mapping) -> Table:
    """One row per law: participants, then mean ± SD (ddof = 1) of each error, %."""
    rows = []
    for law in _laws(fits):
        a = fits["comparison"][law]["_attrs"]
        rows.append([law, fmt(a.get(f"{METRICS[0]}_n"))]
                    + [f"{fmt(a.get(f'{m}_mean'))} ± {fmt(a.get(f'{m}_sd'))}" for m in METRICS])
    return Table(("law", "participants") + tuple(f"{m} (%)" for m in METRICS),
                 tuple(tuple(r) for r in rows), (False, True) + (True,) * len(METRICS),
                 "Mean ± SD (sample, ddof = 1) across participants. Err_max, Err_TTP, Err_imp: "
                 "signed percent errors of the peak force, the time to peak and the impulse; "
                 "Err_corr: percent of simulated points outside the ±2 SD corridor; Err_RMSE: "
                 "RMSE as a percent of the mean measured force (Table 4 of the study).")


def correlation_table(fits: Mapping, n: int = N_CORRELATIONS) -> Table:
    """The ``n`` strongest correlations (smallest p, then largest |r|) of an error with a characteristic."""
    c = fits["correlations"]
    corr = {(str(law), str(m), str(ch)): (float(r), float(p), int(k))
            for law, m, ch, r, p, k in zip(c["law"], c["metric"], c["characteristic"], c["r"], c["p"], c["n"])}
    rows = [(law, m, ch, fmt(r), fmt(p), fmt(k)) for law, m, ch, r, p, k in top_correlations(corr, n)]
    return Table(("law", "error", "characteristic", "r", "p", "participants"), tuple(rows),
                 (False, False, False, True, True, True),
                 "Two-tailed Pearson correlation of each participant's error with a characteristic "
                 "(as Tables 6-7 of the study).")


def force_figure(name: str, title: str, impacts: Mapping, fits: Mapping | None,
                 participants: list[str], laws: list[str]) -> figures.Figure:
    """Panels of force against time: corridor, mean curve and every law's curve."""
    rows_n = -(-len(participants) // COLUMNS)
    height_in = 0.4 + 2.1 * rows_n              # 2.1 in per row, room for the legend and labels
    n_sd = float(impacts[participants[0]]["_attrs"].get("n_sd", 2.0))
    with matplotlib.rc_context(PANEL_STYLE):
        fig = figures._new(9.6, height_in, left=0.06, right=0.99, bottom=0.35 / height_in,
                           top=1.0 - 0.55 / height_in, hspace=0.45, wspace=0.25)
        axes = np.atleast_1d(fig.subplots(rows_n, COLUMNS, squeeze=False)).ravel()
        handles = {}
        for ax, pid in zip(axes, participants):
            ref = impacts[pid]
            t_ms = 1e3 * np.asarray(ref["t_s"], dtype=float)
            ax.fill_between(t_ms, ref["lo"], ref["hi"], color="0.85", lw=0, gid=f"corridor-{pid}")
            handles["measured mean"], = ax.plot(t_ms, ref["mean"], color="k", lw=1.4, gid=f"mean-{pid}")
            for k, law in enumerate(laws):
                fit = (fits or {}).get(law, {}).get(pid)
                if fit is None:
                    continue
                handles[law], = ax.plot(1e3 * np.asarray(fit["t_s"], dtype=float), fit["force"],
                                        color=LAW_COLOURS[k % len(LAW_COLOURS)], lw=0.9,
                                        gid=f"{slug(law)}-{pid}")
            t_min = ref["_attrs"].get("t_min_s")
            if t_min is not None:
                ax.axvline(1e3 * float(t_min), color="0.5", ls=":", lw=0.8)
            ax.set_title(pid, fontsize=8)
            ax.tick_params(labelsize=6)
            ax.xaxis.set_major_locator(MaxNLocator(5))
            ax.yaxis.set_major_locator(MaxNLocator(4))
        for ax in axes[len(participants):]:
            ax.set_visible(False)
        for ax in axes[::COLUMNS]:
            ax.set_ylabel("force (N)")
        for ax in axes[max(len(participants) - COLUMNS, 0):len(participants)]:
            ax.set_xlabel("time from impact start (ms)")
        fig.legend(list(handles.values()), list(handles), loc="upper center", ncol=min(len(handles), 8),
                   fontsize=7, frameon=False)
        caption = (f"{title}: each participant's mean curve (black) and ±{n_sd:g} SD corridor (grey), "
                   f"every law's simulated force; dotted: the first minimum after the peak (T_min), "
                   f"the end of the window the errors are computed on.")
        return figures._finish(fig, name, caption)


def append_blocks(trees: ImpactTrees, out: list, figs: list) -> None:
    """The impact section: comparison, correlations, force against time (every participant)."""
    impacts, fits = trees.impacts, trees.fits
    participants = sorted(k for k in impacts if k != "_attrs")
    out.append(Heading(2, "Impact: contact laws against the measured corridors", "impact"))
    if fits is None:
        out.append(Paragraph(f"{len(participants)} participants' corridors; no contact law evaluated "
                             "(run 'seatfit impact')."))
        laws = []
    else:
        laws = _laws(fits)
        how = "fitted to each mean curve" if bool(fits.get("_attrs", {}).get("fitted")) else \
            "from Table 2's regressions"
        out.append(Paragraph(f"{len(participants)} participants, laws {', '.join(laws)}, parameters {how}. "
                             "Errors are percentages over each participant's window, impact start "
                             "to the first minimum after the peak."))
        out.append(Heading(3, "Model comparison", "impact-comparison"))
        out.append(comparison_table(fits))
        out.append(Heading(3, "Strongest correlations", "impact-correlations"))
        out.append(correlation_table(fits))
    out.append(Heading(3, "Force against time", "impact-forces"))
    out.append(Paragraph(f"Every participant, {PANELS} to a figure, in id order."))
    for fig in force_figures(trees):
        figs.append(fig)
        out.append(fig)


def force_figures(trees: ImpactTrees) -> list[figures.Figure]:
    """Every participant's force against time, :data:`PANELS` to a figure, in id order
    (``impact_forces_<k>.svg``); the report's and ``seatfit impact --figures``'s."""
    impacts, fits = trees.impacts, trees.fits
    participants = sorted(k for k in impacts if k != "_attrs")
    laws = _laws(fits) if fits is not None else []
    out = []
    for k in range(0, len(participants), PANELS):
        group = participants[k:k + PANELS]
        out.append(force_figure(f"impact_forces_{k // PANELS + 1}.svg",
                                f"Participants {group[0]}-{group[-1]}", impacts, fits, group, laws))
    return out

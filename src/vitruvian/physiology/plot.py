"""Plot heart rate and oxygen uptake against time, with the task phases shaded.

matplotlib is the optional ``plot`` extra; it is imported only inside :func:`plot_heart_rate`.
"""

from __future__ import annotations

from os import PathLike
from typing import TYPE_CHECKING, Any

from vitruvian.errors import InputError, MissingDependency

if TYPE_CHECKING:
    from vitruvian.physiology.simulate import PhysiologyResult

_PHASE_COLOURS = ("#e8eef7", "#f7efe3", "#e6f2e8", "#f3e6ef", "#efefef", "#f6f3dc")
_REST_COLOUR = "#ffffff"


def plot_heart_rate(result: PhysiologyResult, path: str | PathLike[str] | None = None, *,
                    title: str | None = None, dpi: int = 150) -> Any:
    """Draw heart rate (top) and oxygen uptake (bottom) against time, phases shaded.

    The VO2 panel also shows the steady-state demand (Eq. 17), the heavy-work threshold and
    VO2max (with a % VO2max scale on the right); the heart-rate panel shows the age-predicted
    maximum. Phases other than rest are shaded and labelled above the plot (phases shorter
    than 3 % of the profile are shaded but not labelled).

    Args:
        result: A simulation result.
        path: If given, the figure is saved there (PNG, SVG, PDF by extension).
        title: Figure title (DEFAULT describes the person).
        dpi: Resolution of raster output [dots per inch].

    Returns:
        The matplotlib ``Figure``.

    Raises:
        MissingDependency: matplotlib is not installed (``pip install "vitruvian[plot]"``).
        InputError: The file cannot be written.
    """
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as err:
        raise MissingDependency("heart-rate plots", "plot", err) from err
    from vitruvian.physiology.person import max_heart_rate

    person = result.person
    minutes = result.t / 60.0
    hr_max = max_heart_rate(person.age, formula=result.heart_model.max_heart_rate_formula)
    fig, (ax_hr, ax_vo2) = plt.subplots(2, 1, figsize=(10.0, 7.0), sharex=True,
                                        gridspec_kw={"hspace": 0.08})
    colour_index = 0
    total = max(float(result.t[-1] - result.t[0]), 1.0)
    for span in result.phases:
        if span.activity == "rest":
            colour = _REST_COLOUR
        else:
            colour = _PHASE_COLOURS[colour_index % len(_PHASE_COLOURS)]
            colour_index += 1
        for ax in (ax_hr, ax_vo2):
            ax.axvspan(span.start / 60.0, span.end / 60.0, color=colour, zorder=0, lw=0)
            ax.axvline(span.start / 60.0, color="0.75", lw=0.6, zorder=1)
        if span.end - span.start >= 0.03 * total:  # too narrow a phase stays unlabelled
            ax_hr.text((span.start + span.end) / 120.0, 1.015, span.label, ha="center",
                       va="bottom", fontsize=8.5, color="0.25", clip_on=False,
                       transform=ax_hr.get_xaxis_transform())

    ax_hr.plot(minutes, result.heart_rate, color="#c0392b", lw=1.8, label="heart rate")
    ax_hr.axhline(hr_max, color="#c0392b", lw=0.9, ls=(0, (5, 3)), alpha=0.7,
                  label=f"age-predicted max ({hr_max:.0f} bpm)")
    ax_hr.set_ylabel("heart rate [bpm]")
    low = min(float(result.heart_rate.min()), 60.0)
    ax_hr.set_ylim(10.0 * (low // 10.0) - 10.0, max(hr_max, float(result.heart_rate.max())) + 12.0)

    ax_vo2.plot(minutes, result.vo2, color="#1f5fa8", lw=1.8, label="oxygen uptake VO$_2$")
    ax_vo2.step(minutes, result.vo2_demand, where="post", color="0.35", lw=0.9,
                ls=(0, (4, 2)), label="steady-state demand (Eq. 17)")
    ax_vo2.axhline(result.threshold * result.vo2max, color="#e67e22", lw=0.9, ls=":",
                   label=f"heavy-work threshold ({100 * result.threshold:.0f} % VO$_2$max)")
    ax_vo2.axhline(result.vo2max, color="#1f5fa8", lw=0.9, ls=(0, (5, 3)), alpha=0.7,
                   label=f"VO$_2$max ({result.vo2max:.2f} L/min)")
    ax_vo2.set_ylabel("oxygen uptake [L/min]")
    ax_vo2.set_xlabel("time [min]")
    ax_vo2.set_ylim(0.0, max(result.vo2max, float(result.vo2_demand.max())) * 1.12)
    ax_vo2.set_xlim(minutes[0], minutes[-1])
    handles, labels = [], []
    for ax in (ax_hr, ax_vo2):
        h, lab = ax.get_legend_handles_labels()
        handles += h
        labels += lab
    fig.legend(handles, labels, loc="lower center", ncol=3, fontsize=8.5, frameon=False,
               bbox_to_anchor=(0.5, 0.005))
    peak = result.vo2max
    right = ax_vo2.secondary_yaxis("right", functions=(lambda v: 100.0 * v / peak,
                                                       lambda x: x * peak / 100.0))
    right.set_ylabel("% VO$_2$max", color="0.35")
    right.tick_params(colors="0.35")

    for ax in (ax_hr, ax_vo2):
        ax.grid(True, color="0.85", lw=0.5, zorder=1)
        ax.set_axisbelow(True)
        ax.spines["top"].set_visible(False)
    ax_hr.spines["right"].set_visible(False)
    summary = result.summary()
    fig.suptitle(title or (f"Heart rate and oxygen uptake — {person.sex}, {person.age:g} yr, "
                           f"{person.body_mass:g} kg, {person.stature:g} m ({person.fitness})"),
                 fontsize=11.5, y=0.985)
    fig.text(0.5, 0.935, f"energy {summary.energy:.0f} kJ ({summary.energy_kcal:.0f} kcal) · "
             f"peak HR {summary.peak_heart_rate:.0f} bpm · peak VO$_2$ {summary.peak_vo2:.2f} "
             f"L/min ({100 * summary.peak_vo2 / summary.vo2max:.0f} % VO$_2$max)",
             ha="center", fontsize=9, color="0.3")
    fig.subplots_adjust(left=0.08, right=0.93, top=0.86, bottom=0.155)
    if path is not None:
        try:
            fig.savefig(path, dpi=dpi)
        except OSError as err:
            plt.close(fig)
            raise InputError(f"plot: cannot write {str(path)!r}: {err.strerror}.") from err
        plt.close(fig)
    return fig


__all__ = ["plot_heart_rate"]

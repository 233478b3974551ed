"""The text of ``python -m cpg``: the 5x5 table of success rates and the symmetry report of a gait.

Strings and JSON-ready dicts only; :mod:`cpg.edge.cli` prints them and :mod:`cpg.edge.files` writes them.
"""

from __future__ import annotations

import math

import numpy as np

from ..paper.constants import DEFAULT_DT_S, GAIT_NAMES, Couplings


def _fmt_rate(r: float) -> str:
    return "   \\  " if (r is None or (isinstance(r, float) and math.isnan(r))) else f"{100 * r:5.1f}%"


def format_matrix(matrix: np.ndarray, title: str) -> str:
    """A 5x5 table of rates: rows = source gait ("from"), columns = target gait ("to")."""
    lines = [title, "from \\ to " + "".join(f"{g:>8}" for g in GAIT_NAMES)]
    for i, g in enumerate(GAIT_NAMES):
        lines.append(f"{g:<10}" + "".join(f"{_fmt_rate(matrix[i, j]):>8}" for j in range(len(GAIT_NAMES))))
    return "\n".join(lines)


def describe_gait(gait: str, dt_s: float = DEFAULT_DT_S, duration_s: float = 10.0,
                  analyse_s: float = 2.0) -> tuple[str, dict]:
    """Text and JSON of ``cpg symmetry``: Table "subgroup" beside the template's and the
    simulated trace's symmetries (:func:`cpg.analysis.symmetry.analyse_gait`) and the network's."""
    from ..analysis.symmetry import analyse_gait, report_as_dict

    a = analyse_gait(gait, dt_s, duration_s, analyse_s)
    row, auto = a.paper, a.automorphisms

    def line(label, rep) -> str:
        els = ", ".join(e.label for e in rep.elements)
        return f"{label}: H = {rep.H_name}, K = {rep.K_name}, H/K = {rep.H_over_K}  [{els}]"

    lags = ", ".join(f"{v:.3f}" for v in a.measured.lags)
    text = "\n".join(
        [
            f"{gait}: Table 'subgroup' H = {row.H}, K = {row.K}, H/K = {row.H_over_K}; "
            f"lags of x2..x4 {tuple(round(v, 3) for v in row.lags)}",
            line("  template pattern", a.template),
            line(f"  measured (lags {lags}, last {analyse_s:g} s of {duration_s:g} s)", a.measured),
            f"  network automorphisms (alpha, beta, gamma, delta) = {Couplings().as_tuple()}: "
            f"{auto.name}; omega {auto.generators['omega']}, kappa {auto.generators['kappa']}, "
            f"lambda {auto.generators['lambda']}",
        ]
    )
    data = {
        "gait": gait,
        "paper": {"H": row.H, "K": row.K, "H_over_K": row.H_over_K, "lags": list(row.lags)},
        "template": report_as_dict(a.template),
        "measured": report_as_dict(a.measured),
        "automorphisms": {"name": auto.name, "generators": dict(auto.generators), "order": len(auto.elements)},
    }
    return text, data

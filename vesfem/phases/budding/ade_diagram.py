"""The fixed-α section (v, m0) of the ADE budding diagram (Fig. 4.2; c0 ≠ 0 by the
shift (4.35)–(4.41)), assembled from the ΔA branches (:mod:`vesfem.phases.budding.point`) and
the bifurcation C by branch switching (:mod:`vesfem.phases.budding.tricritical`)."""
from __future__ import annotations

import shlex

from vesfem.core.errors import finite
from vesfem.io.plain import plain
from vesfem.phases.budding.point import budding_point, end_of, pear_energy_branch
from vesfem.phases.budding.tricritical import bifurcation_or_end
from vesfem.phases.budding.verdicts import budding_verdicts
from vesfem.phases.verdicts import lines_of
from vesfem.theory.vesiculation import end_point, limit_area_difference, limit_m0

__all__ = ["budding_diagram", "budding_row", "computed_row"]


def budding_diagram(volumes, alpha: float, c0: float = 0.0, progress=None, *,
                    workers: int | None = None, db=None, **solve_kwargs) -> dict:
    """The (v, m0) section at (α, c0), each line a list of [v, m0], from the branches
    computed at every v of ``volumes``:

    * ``C_pear`` / ``M_pro``: (4.22) at the bifurcation C, m0 = m_C + (2c̄0_C − 2c0)/α,
      where G_a''(m_C) > −α (continuous budding) / < −α (the spinodal of the prolates);
    * ``D_pear``: equal W (4.39)–(4.40); ``M_pear``: G_a'' = −α (4.23)–(4.24);
    * ``L_pear``: (4.26) in closed form, ``L_pear_computed`` extrapolated from the necks;
    * ``tricritical``: [v_T, m0_T] where G_a''(m_C) = −α (4.25), interpolated between
      neighbouring v (None when it is not inside the range); ``E``: the end point;
    * ``nonaxisymmetric_onsets``: lines {branch, m, kind, points [[v, m0], ...]} where the
      pear branch (in m) or the symmetric branch (in c0) loses ("loses") or regains
      stability to the azimuthal number m ≥ 1 (:mod:`vesfem.phases.budding.verdicts`; the m ≥ 1
      spectrum of a ΔA shape is that of the ADE shape at its m0 for every α).

    ``rows`` has the numbers per v (with the onsets along that v's branches and the
    verdicts at C, D^pear, M^pear and the narrowest neck, ``verdict_*``); ``lower_end``
    says how the pear branch that reaches the vesiculation limit ends at smaller m: on
    the symmetric branch ("bifurcation", it is then the branch of C) or in a fold of an
    asymmetric shape ("fold", v ≳ 0.835).
    The volumes are independent and run in parallel on ``workers`` processes (default
    one per core; :func:`vesfem.sweeps.pool.run_tasks`); ``progress`` receives each row
    as it is done.  The ΔA branches come from the results database ``db`` when it holds
    them, and are saved to it when computed (:mod:`vesfem.phases.budding.branch_store`);
    so does each row with its verdicts (:func:`budding_row`): a second diagram of the
    same volumes, α, c0 and options reads every row.
    """
    from vesfem.sweeps.pool import run_tasks

    tasks = [(float(v), alpha, c0, solve_kwargs, db) for v in volumes]
    rows = run_tasks(budding_row, tasks, workers=workers, on_message=progress,
                     preload=("vesfem.phases.budding.ade_diagram",))

    def line(key, keep=lambda r: True):
        return [[r["v"], r[key]] for r in rows if r[key] is not None and keep(r)]

    tricritical = None
    for a, b in zip(rows, rows[1:], strict=False):
        fa, fb = a["g2_C"] + alpha, b["g2_C"] + alpha
        if fa * fb <= 0 and fa != fb:
            t = fa / (fa - fb)
            tricritical = [a["v"] + t * (b["v"] - a["v"]), a["m0_C"] + t * (b["m0_C"] - a["m0_C"])]
            break
    return {"alpha": alpha, "c0": c0, "rows": rows,
            "C_pear": line("m0_C", lambda r: r["g2_C"] > -alpha),
            "M_pro": line("m0_C", lambda r: r["g2_C"] <= -alpha),
            "D_pear": line("D"), "M_pear": line("M_pear"), "L_pear": line("L"),
            "L_pear_computed": line("L_computed"), "tricritical": tricritical,
            "E": list(end_point(alpha, c0)),
            "nonaxisymmetric_onsets": lines_of(rows, "m0")}


def budding_row(v: float, alpha: float, c0: float, solve_kwargs: dict, db=None) -> dict:
    """The numbers of :func:`budding_diagram` at one ``v``, plain JSON values (a pool
    task: the row also goes to the parent's progress through
    :func:`vesfem.sweeps.pool.emit`).  Read from, or saved to, the results database
    ``db`` (kind ``budding-row``, keyed by v, α, c0 and the solve options; the code
    hash covers the m ≥ 1 verdicts' vesfem/fem), computed once (:func:`computed_row`)."""
    from vesfem.io.diagram_store import stored_document
    from vesfem.sweeps.pool import emit

    # + 0.0: −0.0 is 0.0, one key
    v, c0 = finite("v", v) + 0.0, finite("c0", c0) + 0.0
    alpha = finite("alpha", alpha, minimum=0.0, strict=True)
    settings = {k: solve_kwargs[k] for k in sorted(solve_kwargs)}
    params = {"v": v, "alpha": alpha, "c0": c0, "settings": settings}
    code = ("from vesfem.phases.budding.ade_diagram import budding_row; "
            f"print(budding_row({v!r}, {alpha!r}, {c0!r}, {settings!r}))")
    row = stored_document(db, "budding-row", params,
                          lambda: computed_row(v, alpha, c0, solve_kwargs, db),
                          f"python -c {shlex.quote(code)}")
    emit(row)
    return row


def computed_row(v: float, alpha: float, c0: float, solve_kwargs: dict, db=None) -> dict:
    """:func:`budding_row` computed, never read from ``db`` (its ΔA branches and the
    bifurcation C are: :mod:`vesfem.phases.budding.branch_store`), as plain JSON values
    (:func:`vesfem.io.plain.plain`: lists, None for a non-finite number)."""
    pear = pear_energy_branch(v, db=db, **solve_kwargs)
    point = budding_point(v, alpha, c0, pear=pear, db=db, **solve_kwargs)
    end = end_of(pear)
    c = bifurcation_or_end(v, pear, db=db, **solve_kwargs)
    row = {"v": v, "lower_end": end["kind"], "m_C": c["m_C"], "c0_bar_C": c["c0_bar_C"],
           "g2_C": c["g2_C"], "m0_C": c["m_C"] + (2.0 * c["c0_bar_C"] - 2.0 * c0) / alpha,
           "D": point.m0_discontinuous, "M_pear": point.m0_pear_spinodal,
           "L": float(limit_m0(limit_area_difference(v), alpha, c0)),
           "L_computed": point.m0_limit_extrapolated}
    budding_verdicts(row, pear, point.prolate, alpha, c0)
    return plain(row)


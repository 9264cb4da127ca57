"""The SC phase diagram in the (v, c0) plane (Seifert, Berndl and Lipowsky 1991, Fig. 8)
from traced fixed-c0 sections (:func:`vesfem.phases.plane.section.traced_section`).

Each c0 is one task on the process pool or dask (:func:`vesfem.sweeps.pool.run_tasks`);
with a results database every finished section is stored at once (the ``diagrams``
table, kind ``plane-section``, keyed by c0, the volumes, the branches and the solver
settings) and a rerun reads it back
instead of tracing it again, so an interrupted diagram loses nothing it finished.
The lines join the sections' transitions and branch points of one name across c0
(each point a solved state of its section), and each grid point (v, c0) is labelled by
its lowest-energy branch from the sections' solved rows.
"""
from __future__ import annotations

from pathlib import Path

from vesfem.phases.plane.section import PLANE_BRANCHES, traced_section

__all__ = ["SECTION_KIND", "LINE_KINDS", "stored_sections", "save_section", "plane_diagram",
           "lines_of", "regions_of"]

SECTION_KIND = "plane-section"
#: the kind of a line by the record it joins (a transition's order, a branch point's kind).
LINE_KINDS = {1: "first-order", 2: "continuous", "fold": "fold",
              "bifurcation": "bifurcation"}


def _params(c0: float, volumes, branches, solve_kwargs: dict) -> dict:
    """What a stored section is keyed by: c0, the volumes, the branches, the settings."""
    return {"c0": float(c0), "v": [float(v) for v in volumes], "branches": list(branches),
            "settings": {k: solve_kwargs[k] for k in sorted(solve_kwargs)}}


def stored_sections(db, volumes, branches=PLANE_BRANCHES, solve_kwargs=None) -> dict:
    """The current plane sections of ``db`` with these volumes, branches and settings,
    by c0 ({} without a database)."""
    if db is None or not Path(db).exists():
        return {}
    from vesfem.io.diagram_store import load_diagrams

    key = _params(0.0, volumes, branches, solve_kwargs or {})
    return {d.params["c0"]: d.document for d in load_diagrams(db, SECTION_KIND)
            if d.current and {**d.params, "c0": 0.0} == key}


def save_section(db, section: dict, volumes, branches=PLANE_BRANCHES,
                 solve_kwargs=None) -> None:
    """Store the traced ``section`` (its own c0) in ``db`` under its key."""
    from vesfem.io.diagram_store import save_diagram

    c0 = section["c0"]
    save_diagram(db, SECTION_KIND, _params(c0, volumes, branches, solve_kwargs or {}), section,
                 f"vesfem phases --model sc --c0 {c0:.10g} --v "
                 + ",".join(f"{v:.10g}" for v in volumes) + " --json")


def _task(c0: float, volumes, branches, solve_kwargs: dict) -> dict:
    from vesfem.sweeps.pool import emit

    out = traced_section(c0, volumes, branches=branches, **solve_kwargs)
    emit(c0)
    return out


def lines_of(sections: list[dict]) -> list[dict]:
    """``{"name", "kind", "points": [[v, c0], ...]}`` for every transition and branch
    point name of ``sections``, the points in increasing c0."""
    lines: dict[tuple, list] = {}
    for section in sorted(sections, key=lambda s: s["c0"]):
        records = [(t["name"], LINE_KINDS[t["order"]], t) for t in section["transitions"]]
        records += [(b["name"], LINE_KINDS[b["kind"]], b) for b in section["branch_points"]]
        for name, kind, r in records:
            lines.setdefault((name, kind), []).append([r["v"], section["c0"]])
    return [{"name": name, "kind": kind, "points": points}
            for (name, kind), points in sorted(lines.items())]


def regions_of(sections: list[dict]) -> list[dict]:
    """``{"v", "c0", "phase", "energy_over_8pi", "stable_all_m",
    "lowest_nonaxisymmetric"}`` per solved grid point: the branch of lowest energy among
    those solved there and its verdict against m >= 1 (no entry where none was)."""
    out = []
    for section in sorted(sections, key=lambda s: s["c0"]):
        for row in section["rows"]:
            energies = {k: e for k, e in row.items()
                        if k not in ("v", "verdicts") and e is not None}
            if energies:
                phase = min(energies, key=energies.get)
                out.append({"v": row["v"], "c0": section["c0"], "phase": phase,
                            "energy_over_8pi": energies[phase],
                            **row.get("verdicts", {}).get(
                                phase, {"stable_all_m": None,
                                        "lowest_nonaxisymmetric": None})})
    return out


def plane_diagram(c0_values, volumes, *, branches=PLANE_BRANCHES, workers: int | None = None,
                  dask: bool = False, progress=None, db=None, **solve_kwargs) -> dict:
    """The (v, c0) diagram: one traced section of ``branches`` per c0 of ``c0_values``
    over the range of ``volumes`` (rows solved at each), in parallel, resumed from and
    saved to ``db`` (keyed by c0 and the volumes; give another ``db`` for other
    ``branches`` or solver settings).
    Returns ``{"model", "plane", "lines", "regions", "sections", "reused"}`` (``reused``:
    the c0 read back from the database)."""
    from vesfem.sweeps.pool import run_tasks

    volumes = sorted(float(v) for v in volumes)
    c0_values = sorted(float(c) for c in c0_values)
    done = stored_sections(db, volumes, branches, solve_kwargs)
    todo = [c for c in c0_values if c not in done]

    def save(i: int, section: dict) -> None:
        if db is not None:
            save_section(db, section, volumes, branches, solve_kwargs)

    computed = run_tasks(_task, [(c, volumes, tuple(branches), solve_kwargs) for c in todo],
                         workers=workers,
                         dask=dask, on_message=progress, on_result=save,
                         preload=("vesfem.phases.plane.section",))
    sections = [done[c] for c in c0_values if c in done] + list(computed)
    sections.sort(key=lambda s: s["c0"])
    return {"model": "sc", "plane": "v,c0", "lines": lines_of(sections),
            "regions": regions_of(sections), "sections": sections,
            "reused": [c for c in c0_values if c in done]}

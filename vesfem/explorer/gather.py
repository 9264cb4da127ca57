"""What a results database holds that the explorer draws, gathered as plain JSON.

Every table gives diagrams (:func:`gather`): the stored diagram documents
(:mod:`vesfem.io.diagram_store`) with the shapes of their branches (ADE budding
diagrams in (v, m0) from the stored ΔA branches, mapped by (4.13)–(4.14); the traced
fixed-c0 SC sections in (v, E/8π) and, where several share one grid, the (v, c0)
diagram they make; the ΔA (v, Δa) and ADE (v, m0) diagrams beyond budding, their
transition lines and regions), the fixed-volume sequences E(Δ) from the stored candidates, the
energy branches G(Δa) that no diagram uses, and the sweeps (E/8π along each chain).
The ΔA and ADE planes are drawn by :mod:`vesfem.explorer.planes`, the lines
(:func:`~vesfem.explorer.figures.drawn_line`) by :mod:`vesfem.explorer.figures`.
A diagram is ``lines`` (drawn: lines, transitions, branch points, with hover text) and
``branches`` (series of stored shapes: ``x``, ``y``, the slider coordinate ``coord``, a
``group`` of branches at one state, and per point the index of its shape record in
``shapes`` (:mod:`vesfem.explorer.records`) and its ``competitors``: the shapes of the
group's branches at the same state).  Nothing is solved: every shape is read.
"""
from __future__ import annotations

import json
import math
import zlib
from collections import defaultdict
from pathlib import Path

import numpy as np

from vesfem.core.errors import ParameterError
from vesfem.explorer.figures import drawn_line as _line
from vesfem.explorer.figures import verdict_text as _verdict
from vesfem.explorer.planes import ade_plane_diagram, da_plane_diagram
from vesfem.explorer.records import contour_record, number, outline_record, shape_record
from vesfem.io.database import POINT_COLUMNS, current_code, open_db

__all__ = ["gather"]

EIGHT_PI = 8.0 * math.pi


class _Page:
    """The diagrams and shape records being gathered."""

    def __init__(self):
        self.diagrams: list[dict] = []
        self.shapes: list[dict] = []

    def shape(self, record: dict) -> int:
        self.shapes.append(record)
        return len(self.shapes) - 1

    def diagram(self, kind: str, title: str, x_label: str, y_label: str, coord_label: str,
                command: str = "", current: bool = True, panel=None) -> dict:
        d = {"id": f"{kind}-{len(self.diagrams)}", "kind": kind, "title": title,
             "x_label": x_label, "y_label": y_label, "coord_label": coord_label,
             "panel": panel, "command": command, "current": current, "lines": [],
             "branches": []}
        self.diagrams.append(d)
        return d


def _branch(diagram: dict, name: str, group: str, x, y, coord, shape_ids, text,
            at=None) -> None:
    """Add a branch of shapes; ``at``: its points' places in the main plot when the
    branches are drawn in the diagram's own ``panel``."""
    order = np.argsort(coord, kind="stable") if diagram["kind"] == "sweep" \
        else np.arange(len(coord))
    diagram["branches"].append({
        "name": name, "group": group,
        **{key: [number(values[i]) for i in order] for key, values in
           (("x", x), ("y", y), ("coord", coord))},
        "shapes": [int(shape_ids[i]) for i in order], "text": [text[i] for i in order],
        "at": None if at is None else [[number(a) for a in at[i]] for i in order]})


def _pieces(coord: list[float]) -> list[range]:
    """Index ranges of ``coord`` along which it is monotonic."""
    turns = [i for i in range(1, len(coord) - 1)
             if (coord[i] - coord[i - 1]) * (coord[i + 1] - coord[i]) < 0]
    edges = [0, *turns, len(coord) - 1]
    return [range(a, b + 1) for a, b in zip(edges[:-1], edges[1:], strict=True)] or \
        [range(len(coord))]


def _competitors(diagram: dict) -> None:
    """Per branch point the shapes of its group's branches at the same state: on each
    monotonic piece of a branch's coordinate that spans the point's, the nearest point
    (the point itself left out)."""
    groups = defaultdict(list)
    for b in diagram["branches"]:
        groups[b["group"]].append(b)
    for b in diagram["branches"]:
        b["competitors"] = []
        for i, x in enumerate(b["coord"]):
            found = []
            for other in groups[b["group"]]:
                for piece in _pieces(other["coord"]):
                    values = [other["coord"][k] for k in piece]
                    if len(values) > 1 and not min(values) <= x <= max(values):
                        continue
                    k = min(piece, key=lambda k: abs(other["coord"][k] - x))
                    if len(values) == 1 and abs(values[0] - x) > 1e-9 * max(1.0, abs(x)):
                        continue
                    if other["shapes"][k] != b["shapes"][i] and other["shapes"][k] not in found:
                        found.append(other["shapes"][k])
            b["competitors"].append(found)


# ----------------------------------------------------------------------------- reading
def _branch_rows(conn) -> dict[tuple[str, float], tuple]:
    """The stored ΔA/SC branch per (kind, v): this code's latest row, else the latest."""
    here, out = current_code(), {}
    for kind, v, settings, blob, _, version, code in conn.execute(
            "SELECT kind, v, settings, shapes, finished_at, vesfem_version, code_hash "
            "FROM branches ORDER BY finished_at"):
        current = (version, code) == here
        old = out.get((kind, v))
        if old is None or current or not old[2]:
            out[(kind, v)] = (settings, blob, current)
    return out


class _Branches:
    """The decoded shapes of the stored branches, each decoded once; which were used."""

    def __init__(self, rows: dict):
        self.rows, self.used, self._cache = rows, set(), {}

    def shapes(self, kind: str, v: float):
        from vesfem.io.shape_codec import decode_shapes

        key = next((k for k in self.rows if k[0] == kind and abs(k[1] - v) <= 1e-12), None)
        if key is None:
            return None
        self.used.add(key)
        if key not in self._cache:
            try:
                self._cache[key] = decode_shapes(self.rows[key][1])
            except ValueError:
                self._cache[key] = None
        return self._cache[key]

    def energy_branch(self, kind: str, v: float):
        from vesfem.phases.budding.point import EnergyBranch

        shapes = self.shapes(kind, v)
        return None if not shapes else EnergyBranch.of(v, kind, shapes)


def _candidate_sweeps(conn) -> dict[tuple[float, str], dict]:
    """{(volume, settings): {label: [PhasePoint]}} of the candidates table."""
    from vesfem.phases.fixed_volume.candidates import PhasePoint

    out = defaultdict(dict)
    for volume, settings, label, blob in conn.execute(
            "SELECT volume, settings, label, points FROM candidates ORDER BY volume, label"):
        try:
            points = [PhasePoint.from_summary(d) for d in json.loads(zlib.decompress(blob))]
        except (zlib.error, ValueError, KeyError, TypeError):
            continue
        out[(volume, settings)][label] = points
    return out


# ----------------------------------------------------------------------------- diagrams
def _budding(page: _Page, stored, branches: _Branches) -> None:
    doc = stored.document
    alpha, c0 = doc["alpha"], doc["c0"]
    d = page.diagram("budding", f"ADE budding diagram, α = {alpha:g}, c0 = {c0:g} (R_A = 1)",
                     "reduced volume v", "m0", "m0", stored.command, stored.current,
                     panel={"title": "the stored branches: W/8π(m0) at each v",
                            "x_label": "m0", "y_label": "W/8π"})
    for key, name, symbol in (("C_pear", "C^pear (continuous budding)", "circle"),
                              ("M_pro", "M^pro (prolate spinodal)", "square"),
                              ("D_pear", "D^pear (discontinuous budding)", "diamond"),
                              ("M_pear", "M^pear (pear spinodal)", "triangle-up"),
                              ("L_pear", "L^pear (vesiculation, 4.26)", "x"),
                              ("L_pear_computed", "L^pear from the necks", "cross")):
        pts = doc.get(key) or []
        d["lines"].append(_line(name, pts, [f"{name}<br>v = {p[0]:.5g}<br>m0 = {p[1]:.6g}"
                                            for p in pts], symbol=symbol))
    for key, name in (("tricritical", "tricritical point"), ("E", "E (equal spheres)")):
        if doc.get(key):
            p = doc[key]
            d["lines"].append(_line(name, [p], [f"{name}<br>v = {p[0]:.5g}<br>m0 = {p[1]:.6g}"],
                                    mode="markers", symbol="star"))
    for row in doc["rows"]:
        v = row["v"]
        for kind in ("pear", "prolate"):
            branch = branches.energy_branch(kind, v)
            if branch is None:
                continue
            m0, w = branch.mapped(alpha, c0)
            ids, text = [], []
            for s, x, y in zip(branch.shapes, m0, w, strict=True):
                command = (f"vesfem solve --model ade --v {v:.10g} --c0 {c0:.10g} --m0 "
                           f"{x:.10g} --alpha {alpha:.10g} --branch {kind} --json")
                ids.append(page.shape(shape_record(
                    s, y, "W", command, numbers=[("m0 (4.13)", x), ("W/8π", y / EIGHT_PI)],
                    note=f"the ΔA {kind} branch at v = {v:g} as an ADE shape at "
                         f"α = {alpha:g}, c0 = {c0:g}")))
                text.append(f"{kind}, v = {v:.5g}<br>m0 = {x:.6g}<br>W/8π = {y / EIGHT_PI:.7g}")
            _branch(d, f"{kind}, v = {v:g}", f"v = {v:g}", m0, w / EIGHT_PI, m0, ids, text,
                    at=[[v, x] for x in m0])


def _section(page: _Page, stored) -> None:
    """A traced fixed-c0 SC section (:mod:`vesfem.phases.plane.section`) in (v, E/8π):
    each branch's path, its transitions and branch points, and the rows' solved shapes
    with their verdicts (the shapes themselves are not stored: no shape panel)."""
    doc = stored.document
    c0 = doc["c0"]
    d = page.diagram("section", f"SC section at c0 = {c0:g} (R_A = 1)", "reduced volume v",
                     "E/8π", "v", stored.command, stored.current)
    for name, pts in doc["branches"].items():
        d["lines"].append(_line(name, pts, [f"{name}<br>v = {p[0]:.5g}<br>E/8π = {p[1]:.7g}"
                                            for p in pts], dash="dot"))
    for t in [*doc["transitions"], *doc["branch_points"]]:
        what = (f"{t['from']} → {t['to']}, order {t['order']}" if "from" in t else
                f"{t['kind']} of the {t['branch']} branch")
        d["lines"].append(_line(t["name"], [[t["v"], t["energy_over_8pi"]]],
                                [f"{t['name']}: {what}<br>v = {t['v']:.5g}<br>E/8π = "
                                 f"{t['energy_over_8pi']:.7g}"
                                 f"{_verdict(t, '_from' if 'from' in t else '')}"],
                                mode="markers",
                                symbol="diamond-open" if "from" in t else "star"))
    for name in doc["branches"]:
        solved = [(r["v"], r[name], r["verdicts"].get(name, {})) for r in doc["rows"]
                  if r.get(name) is not None]
        d["lines"].append(_line(f"{name}, solved at the rows", [[v, e] for v, e, _ in solved],
                                [f"{name} solved at v = {v:.5g}<br>E/8π = {e:.7g}"
                                 f"{_verdict(verdict)}" for v, e, verdict in solved],
                                mode="markers", symbol="square-open"))


def _plane(page: _Page, sections: list) -> None:
    """The SC (v, c0) diagram of the stored sections of one grid (the same volumes,
    branches and settings): their lines joined across c0
    (:func:`vesfem.phases.plane.diagram.lines_of`) and each row's lowest solved branch."""
    from vesfem.phases.plane.diagram import lines_of, regions_of

    docs = [s.document for s in sections]
    c0s = sorted(doc["c0"] for doc in docs)
    d = page.diagram("plane", f"SC (v, c0) diagram, c0 = {c0s[0]:g} … {c0s[-1]:g} "
                     f"(R_A = 1)", "reduced volume v", "c0", "v",
                     sections[-1].command, all(s.current for s in sections))
    for line in lines_of(docs):
        d["lines"].append(_line(line["name"], line["points"],
                                [f"{line['name']} ({line['kind']})<br>v = {v:.5g}, c0 = "
                                 f"{c:.5g}" for v, c in line["points"]],
                                dash="solid" if line["kind"] == "first-order" else "dash"))
    phases = defaultdict(list)
    for r in regions_of(docs):
        phases[r["phase"]].append(r)
    for phase, rows in phases.items():
        d["lines"].append(_line(f"lowest: {phase}", [[r["v"], r["c0"]] for r in rows],
                                [f"lowest solved branch: {phase}<br>v = {r['v']:.5g}, c0 = "
                                 f"{r['c0']:.5g}<br>E/8π = {r['energy_over_8pi']:.7g}"
                                 f"{_verdict(r)}" for r in rows],
                                mode="markers", symbol="square"))


def _sequence(page: _Page, volume: float, candidates: dict, stored) -> None:
    doc = stored.document if stored is not None else None
    command = stored.command if stored is not None else \
        f"vesfem phases --model sc --volume {volume:.10g} --json"
    d = page.diagram("sequence", f"SC phases at fixed volume V = {volume:g} (C0 = 1)",
                     "excess area Δ", "E (κ)", "Δ", command,
                     stored.current if stored is not None else True)
    if doc is not None:
        low = [[p["delta"], p["energy"]] for p in doc["points"]]
        d["lines"].append(_line("lowest", low, [f"lowest: {p['phase']}<br>Δ = {p['delta']:.6g}"
                                                f"<br>E = {p['energy']:.7g}"
                                                for p in doc["points"]], mode="lines"))
        for t in doc["transitions"]:
            d["lines"].append(_line(
                f"{t['from']} → {t['to']}", [[t["delta"], t["energy"]]],
                [f"{t['from']} → {t['to']} (order {t['order']}, {t.get('located', '')})<br>"
                 f"Δ = {t['delta']:.7g}<br>E = {t['energy']:.7g}"
                 f"{_verdict(t, '_from')}"], mode="markers",
                symbol="circle-open" if t["order"] == 1 else "circle"))
    for label, points in candidates.items():
        branch = {"E": "prolate", "N": "necked"}.get(label)
        ids, text = [], []
        for q in points:
            cmd = (f"vesfem solve --model sc --volume {volume:.10g} --excess-area "
                   f"{q.excess_area:.10g} --branch {branch} --json") if branch else command
            ids.append(page.shape(outline_record(q, cmd)))
            text.append(f"{label}<br>Δ = {q.excess_area:.6g}<br>E = {q.energy:.7g}")
        x = [q.excess_area for q in points]
        _branch(d, label, f"V = {volume:g}", x, [q.energy for q in points], x, ids, text)


def _energy_branches(page: _Page, branches: _Branches) -> None:
    left = sorted(k for k in branches.rows if k not in branches.used)
    if not left:
        return
    d = page.diagram("branches", "ΔA/SC energy branches at fixed v (R_A = 1)", "Δa",
                     "G/8π", "Δa", "", all(branches.rows[k][2] for k in left))
    for kind, v in left:
        b = branches.energy_branch(kind, v)
        if b is None:
            continue
        ids, text = [], []
        for s in b.shapes:
            da = s.reduced_area_difference
            model = "da" if kind == "pear" else "sc"
            param = f"--delta-a {da:.10g}" if kind == "pear" else f"--c0 {s.c0_bar:.10g}"
            ids.append(page.shape(shape_record(
                s, s.bending_energy, "G", f"vesfem solve --model {model} --v {v:.10g} "
                f"{param} --branch {kind} --json", numbers=[("G/8π", s.bending_energy /
                                                             EIGHT_PI)])))
            text.append(f"{kind}, v = {v:.5g}<br>Δa = {da:.6g}<br>G/8π = "
                        f"{s.bending_energy / EIGHT_PI:.7g}")
        da = [s.reduced_area_difference for s in b.shapes]
        _branch(d, f"{kind}, v = {v:g}", f"v = {v:g}", da, b.energy / EIGHT_PI, da, ids, text)


def _sweep_command(row: dict) -> str:
    args = [f"vesfem solve --model {row['model']}"]
    names = ("volume", "excess_area") if row["units"] == "C0" or row.get("v") is None \
        else ("v", "c0", "m", "m0", "alpha")
    for c in names:
        if row.get(c) is not None:
            args.append(f"--{c.replace('_', '-')} {row[c]:.10g}")
    return " ".join([*args, f"--branch {row['branch']} --json"])


def _sweeps(page: _Page, path: Path) -> None:
    from vesfem.sweeps.results import load_results

    df = load_results(path, contours=True, status="converged")
    if df.empty:
        return
    chains = defaultdict(list)
    for row in df.to_dict("records"):
        if row["contour"] is not None:
            chains[(row["model"], row["units"], row["branch"], row["chain"])].append(row)
    plots = {}
    for (model, units, branch, _), rows in chains.items():
        values = {c: {r[c] for r in rows if r[c] is not None and not math.isnan(r[c])}
                  for c in POINT_COLUMNS}
        along = next((c for c in POINT_COLUMNS if len(values[c]) > 1), "v")
        fixed = [(c, next(iter(values[c]))) for c in POINT_COLUMNS
                 if c != along and len(values[c]) == 1 and not
                 (units == "C0" and c in ("v", "c0"))]
        key = (model, units, along)
        if key not in plots:
            plots[key] = page.diagram("sweep", f"sweep: {model} shapes, E/8π along {along} "
                                      f"({units} units)", along, "E/8π", along,
                                      "vesfem sweep ... --db", bool(all(r["current"]
                                                                        for r in rows)))
        label = ", ".join(f"{c} = {x:g}" for c, x in fixed)
        ids = [page.shape(contour_record(r["contour"], r, _sweep_command(r))) for r in rows]
        x = [r[along] for r in rows]
        y = [r["energy_over_8pi"] for r in rows]
        _branch(plots[key], f"{branch}, {label}", label, x, y, x, ids,
                [f"{branch}, {label}<br>{along} = {a:.6g}<br>E/8π = {b:.7g}"
                 for a, b in zip(x, y, strict=True)])


def gather(path) -> dict:
    """The page data of the results database at ``path``: ``db``, ``diagrams`` and
    ``shapes``.  ParameterError when the file is missing, not a results database, or
    holds nothing drawable; a results database of an older schema is upgraded first."""
    from vesfem.io.diagram_store import load_diagrams

    path = Path(path)
    # an existing database of an older schema is brought to this one (it gains the
    # diagrams table, empty); a missing one is not created
    conn = open_db(path, create=path.exists())
    try:
        branches = _Branches(_branch_rows(conn))
        sequences = _candidate_sweeps(conn)
    finally:
        conn.close()
    try:
        stored = load_diagrams(path)
    except ValueError as e:
        raise ParameterError(f"db {str(path)!r}: {e}") from None
    page = _Page()
    for s in stored:
        if s.kind == "budding":
            _budding(page, s, branches)
        elif s.kind == "plane-section":
            _section(page, s)
        elif s.kind == "da-plane":
            da_plane_diagram(page, s)
        elif s.kind == "ade-plane":
            ade_plane_diagram(page, s)
    grids = defaultdict(list)   # the (v, c0) diagrams: sections of one grid, two c0 or more
    for s in stored:
        if s.kind == "plane-section":
            grids[json.dumps({k: x for k, x in s.params.items() if k != "c0"},
                             sort_keys=True)].append(s)
    for sections in grids.values():
        if len({s.params["c0"] for s in sections}) > 1:
            _plane(page, sections)
    documents = {round(s.params["volume"], 9): s for s in stored if s.kind == "sequence"}
    for (volume, _), candidates in sequences.items():
        _sequence(page, volume, candidates, documents.get(round(volume, 9)))
    _energy_branches(page, branches)
    _sweeps(page, path)
    for d in page.diagrams:
        _competitors(d)
        d["lines"] = [line for line in d["lines"] if line["x"]]
    page.diagrams = [d for d in page.diagrams if d["branches"] or d["lines"]]
    if not page.diagrams:
        raise ParameterError(f"db {str(path)!r} holds nothing to draw: no diagrams, "
                             "branches, candidates or converged sweep points")
    return {"db": str(path), "diagrams": page.diagrams, "shapes": page.shapes}

"""The page's own JavaScript (run after plotly.js): the diagram chooser, clicks, the
branch slider, the shape panel (numbers, meridian section and revolved surface coloured
by the mean curvature H) and the competing shapes at the selected state.  It reads the
JSON of ``<script id="vesfem-data">`` (:mod:`vesfem.explorer.page`).  It marks
``vesfem-diagram`` and ``vesfem-shape`` (performance.mark) when a diagram and a shape are
drawn, which benchmarks/bench_explorer.py reads."""

SCRIPT = r"""
"use strict";
const DATA = JSON.parse(document.getElementById("vesfem-data").textContent);
const state = {d: -1, b: 0, p: 0};
const $ = (id) => document.getElementById(id);
const CONFIG = {displaylogo: false, responsive: true};

function fmt(x) {
  if (x === null || x === undefined) return "—";
  if (x === 0) return "0";
  return Math.abs(x) >= 1e-4 && Math.abs(x) < 1e6 ? Number(x.toPrecision(8)).toString()
                                                 : x.toExponential(6);
}

function hRange(rec) {
  let lo = Infinity, hi = -Infinity;
  for (const piece of rec.pieces) for (const h of piece.h) {
    if (isFinite(h)) { lo = Math.min(lo, h); hi = Math.max(hi, h); }
  }
  if (!isFinite(lo)) { lo = -1; hi = 1; }
  if (hi - lo < 1e-9) { lo -= 0.5; hi += 0.5; }
  return [lo, hi];
}

function meridian(rec, small) {
  const [lo, hi] = hRange(rec);
  const traces = [];
  rec.pieces.forEach((piece, k) => {
    const r = piece.r.map((x) => -x).reverse().concat(piece.r);
    const z = piece.z.slice().reverse().concat(piece.z);
    const h = piece.h.slice().reverse().concat(piece.h);
    traces.push({type: "scatter", x: r, y: z, mode: "lines+markers", hoverinfo: "skip",
      line: {color: "#555", width: 1},
      marker: {size: small ? 3 : 5, color: h, cmin: lo, cmax: hi, colorscale: "RdBu",
               showscale: !small && k === 0,
               colorbar: {title: {text: "H"}, thickness: 12, len: 0.8}},
      showlegend: false});
  });
  const layout = {margin: {l: 40, r: 10, t: small ? 5 : 25, b: 30},
    title: small ? undefined : {text: "meridian section (" + rec.units + ")", font: {size: 12}},
    xaxis: {title: small ? undefined : {text: "r"}, scaleanchor: "y", zeroline: false},
    yaxis: {title: small ? undefined : {text: "z"}, zeroline: false}};
  return [traces, layout];
}

function surface(rec) {
  const [lo, hi] = hRange(rec);
  const n = 48, traces = [];
  rec.pieces.forEach((piece, k) => {
    const x = [], y = [], z = [], c = [];
    for (let i = 0; i < piece.r.length; i++) {
      const rx = [], ry = [], rz = [], rc = [];
      for (let j = 0; j <= n; j++) {
        const phi = 2 * Math.PI * j / n;
        rx.push(piece.r[i] * Math.cos(phi)); ry.push(piece.r[i] * Math.sin(phi));
        rz.push(piece.z[i]); rc.push(piece.h[i]);
      }
      x.push(rx); y.push(ry); z.push(rz); c.push(rc);
    }
    traces.push({type: "surface", x: x, y: y, z: z, surfacecolor: c, cmin: lo, cmax: hi,
      colorscale: "RdBu", showscale: false, hoverinfo: "skip"});
  });
  const layout = {margin: {l: 0, r: 0, t: 25, b: 0},
    title: {text: "revolved surface, coloured by H (drag to rotate)", font: {size: 12}},
    scene: {aspectmode: "data", xaxis: {visible: false}, yaxis: {visible: false},
            zaxis: {visible: false}}};
  return [traces, layout];
}

function outlineSvg(rec) {
  let lo = Infinity, hi = -Infinity, zlo = Infinity, zhi = -Infinity;
  for (const piece of rec.pieces) {
    for (const r of piece.r) { lo = Math.min(lo, -r); hi = Math.max(hi, r); }
    for (const z of piece.z) { zlo = Math.min(zlo, z); zhi = Math.max(zhi, z); }
  }
  const pad = 0.05 * Math.max(hi - lo, zhi - zlo);
  const paths = rec.pieces.map((piece) => {
    const left = piece.r.map((r, i) => [-r, piece.z[i]]).reverse();
    const right = piece.r.map((r, i) => [r, piece.z[i]]);
    return "<path d='M" + left.concat(right).map((p) => p[0].toFixed(4) + " " +
      (-p[1]).toFixed(4)).join(" L") + "' fill='#d8e4f0' stroke='#1f3a5f' " +
      "stroke-width='" + (0.01 * (zhi - zlo + hi - lo)).toFixed(4) + "'/>";
  }).join("");
  return "<svg viewBox='" + (lo - pad) + " " + (-zhi - pad) + " " + (hi - lo + 2 * pad) +
    " " + (zhi - zlo + 2 * pad) + "' width='100%' height='100%'>" + paths + "</svg>";
}

function stabilityText(rec) {
  if (!rec.stability) return "not computed for this shape";
  const unstable = rec.stability.filter((e) => e[1] !== null && e[1] < 0).map((e) => e[0]);
  const verdict = unstable.length ? "unstable to m = " + unstable.join(", ")
                                  : "stable to every m computed";
  return verdict + " (lowest λ per m: " +
    rec.stability.map((e) => "m = " + e[0] + ": " + fmt(e[1])).join(", ") + ")";
}

function showShape(index, branchName) {
  const rec = DATA.shapes[index];
  const energy = $("shape-energy");
  energy.textContent = fmt(rec.energy);
  energy.dataset.value = String(rec.energy);
  $("shape-energy-name").textContent = rec.energy_name + " (κ)";
  $("shape-branch").textContent = branchName;
  const rows = rec.numbers.map((row) =>
    "<tr><th>" + row[0] + "</th><td>" + fmt(row[1]) + "</td></tr>").join("");
  $("shape-numbers").innerHTML = rows;
  $("shape-stability").textContent = stabilityText(rec);
  $("shape-command").textContent = rec.command;
  $("shape-note").textContent = rec.note || "";
  const [mt, ml] = meridian(rec, false);
  Plotly.react("meridian", mt, ml, CONFIG);
  const [st, sl] = surface(rec);
  Plotly.react("surface", st, sl, CONFIG);
  performance.mark("vesfem-shape");
}

function branchOf(diagram, shapeIndex) {
  for (const b of diagram.branches) {
    const k = b.shapes.indexOf(shapeIndex);
    if (k >= 0) return [b, k];
  }
  return [null, -1];
}

function showCompetitors(diagram, branch, p) {
  const box = $("competitors");
  box.innerHTML = "";
  const list = [branch.shapes[p]].concat(branch.competitors[p]);
  const here = branch.group + ", " + diagram.coord_label + " = " + fmt(branch.coord[p]);
  $("competitors-title").textContent = list.length > 1
    ? "the competing shapes at " + here + " (the nearest stored point of each branch)"
    : "no other stored shape at " + here;
  list.forEach((index, k) => {
    const rec = DATA.shapes[index];
    const [b, i] = branchOf(diagram, index);
    const card = document.createElement("div");
    card.className = "card" + (k === 0 ? " chosen" : "");
    const plot = document.createElement("div");
    plot.className = "small-plot";
    const caption = document.createElement("div");
    caption.className = "caption";
    caption.textContent = (b ? b.name : "") + ": " + rec.energy_name + " = " + fmt(rec.energy);
    card.appendChild(plot); card.appendChild(caption);
    if (b) card.onclick = () => select(diagram.branches.indexOf(b), i);
    box.appendChild(card);
    plot.innerHTML = outlineSvg(rec);
  });
}

function select(b, p) {
  const diagram = DATA.diagrams[state.d];
  const branch = diagram.branches[b];
  if (!branch) return;
  state.b = b; state.p = p;
  $("branch-select").value = String(b);
  const slider = $("slider");
  slider.max = String(branch.x.length - 1);
  slider.value = String(p);
  const axes = diagram.panel || diagram;
  $("slider-label").textContent = "point " + (p + 1) + " of " + branch.x.length + ": " +
    axes.x_label + " = " + fmt(branch.x[p]) + ", " + axes.y_label + " = " + fmt(branch.y[p]);
  const traces = $("diagram").data.map((t) => t.name);
  const rings = [[traces.indexOf("selected"), [branch.x[p], branch.y[p]]]];
  if (branch.at) rings.push([traces.indexOf("selected-at"), branch.at[p]]);
  for (const [k, xy] of rings) Plotly.restyle("diagram", {x: [[xy[0]]], y: [[xy[1]]]}, [k]);
  showShape(branch.shapes[p], branch.name);
  showCompetitors(diagram, branch, p);
}

function showDiagram(d) {
  state.d = d;
  const diagram = DATA.diagrams[d];
  const fig = DATA.figures[d];
  $("diagram-select").value = String(d);
  $("diagram-command").textContent = (diagram.command || "") +
    (diagram.current ? "" : "  [computed by other vesfem code]");
  const choose = $("branch-select");
  choose.innerHTML = diagram.branches.map((b, i) =>
    "<option value='" + i + "'>" + b.name + "</option>").join("");
  $("controls").style.display = diagram.branches.length ? "" : "none";
  $("shape-panel").style.display = diagram.branches.length ? "" : "none";
  document.body.dataset.ready = "";
  return Plotly.newPlot("diagram", fig.data, fig.layout, CONFIG).then((gd) => {
    gd.on("plotly_click", (ev) => {
      const pt = ev.points.find((q) => Array.isArray(q.customdata));
      if (pt) select(pt.customdata[0], pt.customdata[1]);
    });
    document.body.dataset.ready = String(d);
    performance.mark("vesfem-diagram");
    // the first shape after the diagram is painted
    if (diagram.branches.length) requestAnimationFrame(() => setTimeout(() => select(0, 0), 0));
  });
}

window.addEventListener("DOMContentLoaded", () => {
  const choose = $("diagram-select");
  choose.innerHTML = DATA.diagrams.map((d, i) =>
    "<option value='" + i + "'>" + d.title + "</option>").join("");
  choose.onchange = () => showDiagram(Number(choose.value));
  $("branch-select").onchange = () => select(Number($("branch-select").value), 0);
  $("slider").oninput = () => select(state.b, Number($("slider").value));
  window.vesfemExplorer = {state: state, select: select, showDiagram: showDiagram, data: DATA};
  showDiagram(0);
});
"""

r"""Volumetric locking: linear (P1) against quadratic (P2) tetrahedra as nu approaches 1/2.

Problem
    Lamé's thick cylinder under internal pressure in exact plane strain
    (:mod:`fem_reference.validation.lame`: inner radius a = 10 mm, outer b = 20 mm, E = 2 MPa,
    p = 10 kPa, a quarter ring with symmetry conditions and u_z = 0 on both end faces). The
    closed form :math:`u_r = (1+\nu)/E\,[(1-2\nu) A r + B/r]` stays finite as
    :math:`\nu \to 1/2` (the field becomes divergence-free, :math:`u_r = B (1+\nu)/(E r)`), so
    any growth of the error with :math:`\nu` is the element's, not the problem's.

Measured
    The signed relative error of the mean radial displacement over the inner face's nodes,
    :math:`(\bar u_r(a) - u_r(a))/u_r(a)` (negative: too stiff), for

    - P2: the reference's isoparametric quadratic tetrahedra on gmsh's mesh of size h
      (:func:`fem_reference.validation.lame.run`);
    - P1 on the same mesh's vertices (straight-sided linear tetrahedra, far fewer DOFs);
    - P1 on a mesh of size h/2, about as many DOFs as P2 on h;
    - P2 on h/2 and P1 on h/4 (unless ``--no-refine``), for the observed order of each
      element's error, ``p = log2(|e(2h')| / |e(h')|)`` between its two finest meshes.

Command::

    python -m fem_reference.locking --out reports/locking/

writes ``lame_locking.csv``, ``lame_locking.json`` and ``lame_locking.svg``/``.png``/``.pdf``
(|error| against 0.5 - nu, both on log scales) with ``lame_locking_figure.csv`` (the plotted
points); ``python -m fem_reference.locking --replot reports/locking`` redraws the figure from
the JSON without solving.
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
import time
from pathlib import Path

import numpy as np
import skfem
from skfem.helpers import dot
from skfem.models.elasticity import lame_parameters, linear_elasticity

from .solver import solve_clamped
from .validation import boundary_facets_on, lame
from .validation.gmsh_util import quarter_ring_mesh

#: Poisson's ratios of the study.
NUS = (0.3, 0.4, 0.45, 0.47, 0.49, 0.495, 0.499)


def p1_lame(poisson: float, h: float, a: float = lame.INNER, b: float = lame.OUTER,
            young: float = lame.YOUNG, p: float = lame.PRESSURE) -> dict:
    """Lamé's cylinder on straight-sided P1 tetrahedra: the vertices of gmsh's mesh of size
    ``h`` (m). Returns the signed relative error of the mean inner u_r, nodes and DOFs."""
    t0 = time.perf_counter()
    height = 0.5 * (b - a)
    tm = quarter_ring_mesh(a, b, height, h)
    m2 = tm.mesh
    m = skfem.MeshTet(np.ascontiguousarray(m2.p[:, :m2.nvertices]), m2.t)
    vb = skfem.Basis(m, skfem.ElementVector(skfem.ElementTetP1()), intorder=2)
    K = skfem.asm(linear_elasticity(*lame_parameters(young, poisson)), vb)
    tol = 1e-7 * b
    x = vb.doflocs
    comp = np.arange(vb.N) % 3  # ElementVector(P1): x, y, z of each vertex interleaved
    fixed = np.flatnonzero(((comp == 0) & (np.abs(x[0]) <= tol)) | ((comp == 1) & (np.abs(x[1]) <= tol))
                           | ((comp == 2) & ((np.abs(x[2]) <= tol) | (np.abs(x[2] - height) <= tol))))
    inner = boundary_facets_on(m, lambda y: np.abs(np.hypot(y[0], y[1]) - a) <= tol)
    fb = skfem.FacetBasis(m, vb.elem, facets=inner, intorder=2)

    @skfem.LinearForm
    def pressure(v, w):
        return -p * dot(w.n, v)

    u = solve_clamped(K, fixed, pressure.assemble(fb))
    P = m.p
    r = np.hypot(P[0], P[1])
    ur = (P[0] * u[0::3] + P[1] * u[1::3]) / r
    on = np.abs(r - a) <= tol
    exact = float(lame.exact_ur(a, a, b, p, young, poisson))
    return {"error": float((ur[on].mean() - exact) / exact), "nodes": int(m.nvertices),
            "dofs": int(vb.N), "seconds": time.perf_counter() - t0}


def p2_lame(poisson: float, h: float) -> dict:
    """The reference's P2 solve (:func:`fem_reference.validation.lame.run`), signed error of the
    mean inner u_r."""
    r = lame.run(poisson=poisson, h=h)
    return {"error": (r["ur_inner"] - r["ur_inner_exact"]) / r["ur_inner_exact"],
            "max_error": r["err_inner"], "nodes": r["nodes"], "dofs": r["dofs"],
            "seconds": r["seconds"]}


def study(nus=NUS, h: float | None = None, refine: bool = True, log=print) -> dict:
    r"""P1 (h, h/2 and, with ``refine``, h/4) and P2 (h and, with ``refine``, h/2) errors for
    every nu; ``h`` (m) defaults to (b - a)/8. With ``refine`` each row also holds the
    observed order of convergence of each element's error between its two finest meshes,
    :math:`p = \log_2(|e_{2h'}| / |e_{h'}|)`: locking shows as an error that grows with nu
    *and* converges at a lower rate, not as a larger error on one mesh alone."""
    h = (lame.OUTER - lame.INNER) / 8.0 if h is None else h
    rows = []
    for nu in nus:
        p2 = p2_lame(nu, h)
        p1 = p1_lame(nu, h)
        p1f = p1_lame(nu, h / 2)
        row = {"poisson": nu, "p2_error": p2["error"], "p2_max_nodal_error": p2["max_error"],
               "p2_dofs": p2["dofs"], "p1_error": p1["error"], "p1_dofs": p1["dofs"],
               "p1_fine_error": p1f["error"], "p1_fine_dofs": p1f["dofs"]}
        msg = (f"nu = {nu}: P2 {p2['error']:+.3%} ({p2['dofs']} DOFs), P1 {p1['error']:+.2%} "
               f"({p1['dofs']} DOFs), P1 h/2 {p1f['error']:+.2%} ({p1f['dofs']} DOFs)")
        if refine:
            p2f = p2_lame(nu, h / 2)
            p1ff = p1_lame(nu, h / 4)
            row.update(p2_fine_error=p2f["error"], p2_fine_dofs=p2f["dofs"],
                       p1_finest_error=p1ff["error"], p1_finest_dofs=p1ff["dofs"],
                       p2_order=order(p2["error"], p2f["error"]),
                       p1_order=order(p1f["error"], p1ff["error"]))
            msg += (f"; P2 h/2 {p2f['error']:+.4%} ({p2f['dofs']} DOFs, order {row['p2_order']:.2f}), "
                    f"P1 h/4 {p1ff['error']:+.2%} ({p1ff['dofs']} DOFs, order {row['p1_order']:.2f})")
        rows.append(row)
        log(msg)
    return {"problem": "Lamé cylinder, plane strain (fem_reference.validation.lame)",
            "inner": lame.INNER, "outer": lame.OUTER, "young": lame.YOUNG,
            "pressure": lame.PRESSURE, "h": h, "rows": rows}


def order(coarse: float, fine: float) -> float | None:
    """The observed order of an error halving h: log2(|coarse| / |fine|); None if either is 0."""
    if coarse == 0.0 or fine == 0.0:
        return None
    return float(np.log2(abs(coarse) / abs(fine)))


#: The chart-style labels (crates/report/chart_style.toml) of the curves: P2 is the
#: pipeline's linear reference; P1 on h, h/2, h/4 and P2 on h/2 are not listed in the table
#: (they take the fallback hue and markers of an unlisted family).
SERIES = (("p1_error", "p1_dofs", "P1, h", "p1/h"),
          ("p1_fine_error", "p1_fine_dofs", "P1, h/2", "p1/h2"),
          ("p1_finest_error", "p1_finest_dofs", "P1, h/4", "p1/h4"),
          ("p2_error", "p2_dofs", "P2 (reference), h", "reference/linear"),
          ("p2_fine_error", "p2_fine_dofs", "P2, h/2", "p2/h2"))


def draw(doc: dict):
    r"""|relative error of the mean inner u_r| against :math:`0.5 - \nu`, both log (10^k
    labels), the :math:`\nu` of each point on the top axis; returns the matplotlib figure and
    its :class:`~fem_reference.chart_style.FigureData` (every plotted point)."""
    from . import chart_style as cs

    @cs.styled
    def _draw():
        import matplotlib.pyplot as plt
        from matplotlib.ticker import NullLocator

        rows = doc["rows"]
        x = [0.5 - r["poisson"] for r in rows]
        data = cs.FigureData()
        fig, ax = plt.subplots(figsize=(8.0, 4.2))
        for key, dofs, label, style_label in SERIES:
            if key not in rows[0]:
                continue  # a study run without refinement
            data.plot(ax, "locking", f"{label} ({rows[0][dofs]} DOFs)", x,
                      [abs(r[key]) for r in rows], style_label=style_label, x_unit="1",
                      y_unit="1", floor=None)
        cs.log_axis(ax, "x")
        cs.log_axis(ax, "y")
        ax.invert_xaxis()  # nu grows to the right
        ax.set_xlabel(r"$0.5 - \nu$ (log)")
        ax.set_ylabel(r"$|\bar u_r(a) - u_r(a)|\,/\,|u_r(a)|$")
        top = ax.secondary_xaxis("top")
        top.set_xticks(x, [f"{r['poisson']:g}" for r in rows], rotation=45)
        top.xaxis.set_minor_locator(NullLocator())
        top.set_xlabel(r"Poisson's ratio $\nu$")
        ax.set_title("Locking: Lamé cylinder (plane strain), mean inner $u_r$")
        ax.grid(alpha=0.3, which="major")
        cs.legend_outside(ax, "right")
        fig.tight_layout()
        return fig, data

    return _draw()


def figure(doc: dict, stem: Path) -> list[Path]:
    """The figure (:func:`draw`) as ``STEM.svg``, ``.png``, ``.pdf`` and the plotted points as
    ``STEM_figure.csv`` (``STEM.csv`` is the study's data)."""
    from . import chart_style as cs

    fig, data = draw(doc)
    return cs.save(fig, Path(stem), data)


def replot(directory: Path, log=print) -> list[Path]:
    """Redraw ``lame_locking`` of ``directory`` from its JSON, without solving."""
    path = Path(directory) / "lame_locking.json"
    try:
        doc = json.loads(path.read_text())
    except FileNotFoundError:
        raise FileNotFoundError(f"{path}: no locking study to redraw") from None
    written = figure(doc, path.with_suffix(""))
    log("wrote " + ", ".join(str(p) for p in written))
    return written


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m fem_reference.locking",
                                 description="P1 against P2 tetrahedra as nu -> 1/2 (Lamé cylinder)")
    ap.add_argument("--out", default="reports/locking")
    ap.add_argument("--h", type=float, default=None, help="element size (m), default (b - a)/8")
    ap.add_argument("--no-refine", action="store_true",
                    help="skip the refined meshes (P2 on h/2, P1 on h/4) and the observed orders")
    ap.add_argument("--replot", metavar="FOLDER", default=None,
                    help="redraw FOLDER/lame_locking.json's figure (SVG, PNG, PDF and "
                         "lame_locking_figure.csv) without solving")
    a = ap.parse_args(argv)
    if a.replot is not None:
        from .chart_style import replot_command

        return replot_command(replot, a.replot)
    t0 = time.perf_counter()
    doc = study(h=a.h, refine=not a.no_refine)
    doc["seconds"] = time.perf_counter() - t0
    doc["command"] = " ".join(["python -m fem_reference.locking"] + sys.argv[1:])
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "lame_locking.csv", "w", newline="") as f:
        keys = list(doc["rows"][0])
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        for r in doc["rows"]:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})
    (out / "lame_locking.json").write_text(json.dumps(doc, indent=1))
    figure(doc, out / "lame_locking")
    print(f"{doc['seconds']:.0f} s; wrote {out}/lame_locking.{{csv,json,svg,png,pdf}} and "
          f"lame_locking_figure.csv")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

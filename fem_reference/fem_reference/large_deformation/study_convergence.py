r"""The mesh error of a large-deformation study, from the same study on two or three meshes.

A study of :mod:`fem_reference.large_deformation` gives, at each depth (or force), the
linear reference, the linear material with the deformed-shape gap and the neo-Hookean solid
on *one* mesh, and their differences: the contact-formulation effect, the nonlinear effect,
their sum and the linear reference's error. Both solves of a difference share the mesh, so
part of their discretisation error cancels, but not all. This module reads the study run on
meshes of element sizes :math:`h_1 < h_2 < h_3` (``--h-scale``; the same scene, load, depths
or forces, contact formulation) and estimates the discretisation error of every quantity on
the finest mesh by the grid convergence index (GCI) of Roache, in the three-grid procedure of
Celik et al., "Procedure for estimation and reporting of uncertainty due to discretization in
CFD applications", J. Fluids Eng. 130 (2008) 078001:

- :math:`r_{21} = h_2 / h_1`, :math:`r_{32} = h_3 / h_2`, :math:`\varepsilon_{21} = \phi_2 -
  \phi_1`, :math:`\varepsilon_{32} = \phi_3 - \phi_2`, :math:`s = \mathrm{sign}(\varepsilon_{32}
  / \varepsilon_{21})`;
- the observed order :math:`p = |\ln|\varepsilon_{32}/\varepsilon_{21}| + q(p)| / \ln r_{21}`,
  :math:`q(p) = \ln((r_{21}^p - s)/(r_{32}^p - s))` (fixed-point iteration), at most
  ``P_MAX`` (a larger p would narrow the bar);
- the error estimate of the finest value :math:`e = F_s |\varepsilon_{21}| / (r_{21}^p - 1)`
  with :math:`F_s = 1.25`, in the quantity's own unit (absolute, not relative: an effect may
  be near zero).

Where the three values do not converge monotonically (:math:`s < 0`), their differences do
not shrink with h (the fixed point is negative before Celik et al.'s absolute value), converge
slower than
``P_MIN`` (not yet in the asymptotic range), or only two meshes were run, the order is not
observed: then :math:`F_s = 3` and :math:`p = P_{MIN}` (Roache's
two-grid safety factor with the lowest order admitted), a deliberately wide bar.

The 10 % point of the linear reference's error :math:`\epsilon(d)` is given on the finest mesh
with the interval where :math:`\epsilon(d) \pm e(d)` crosses 10 % (linear interpolation between
the depths, as :func:`fem_reference.large_deformation.crossing`), and on every mesh.

Command::

    python -m fem_reference.large_deformation convergence reports/large_deformation/box_indent_center_shaft_h3.json \
        reports/large_deformation/box_indent_center_shaft_h2.json ... --out reports/large_deformation/

writes ``STEM_convergence.csv`` (one row per depth or force: every quantity on the finest mesh,
on each mesh, its observed order and error estimate), ``STEM_convergence.json`` (the same and
the 10 % points) and ``STEM_convergence.svg``/``.png``/``.pdf`` with ``_figure.csv`` (the two
effects and their sum against depth with their error bars; the error with its band and the 10 %
interval), ``STEM`` the finest study's stem.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

from .study import THRESHOLD, crossing

#: Admitted range of the observed order of convergence: below P_MIN the meshes are not taken
#: as asymptotic (the wide bar); above P_MAX the order is capped there, P2's energy-norm order
#: on smooth solutions (the contact problem's solution is less regular, so a larger observed
#: order says that the coarser values are not yet asymptotic, and capping keeps the bar wide).
P_MIN, P_MAX = 1.0, 2.0
#: Safety factors of the GCI: three meshes with an observed order, otherwise.
FS_OBSERVED, FS_ASSUMED = 1.25, 3.0

#: Quantities compared per row, by load kind: (key, unit).
QUANTITIES = {
    "indent": (("force_linear_N", "N"), ("force_linear_deformed_gap_N", "N"),
               ("force_neo_hookean_N", "N"), ("contact_formulation_effect", "1"),
               ("nonlinear_effect", "1"), ("total_effect", "1"), ("linear_force_error", "1")),
    "force": (("displacement_linear_m", "m"), ("displacement_neo_hookean_m", "m"),
              ("linear_displacement_error", "1")),
}
#: The parameter that identifies a row, by load kind.
PARAMETER = {"indent": "depth_m", "force": "force_N"}
#: The fields that must agree between the studies compared (the mesh may differ, nothing else).
SAME = ("scene", "load", "kind", "young", "poisson", "probe_radius", "penalty_factor",
        "probe_shape", "threshold")


class ConvergenceError(ValueError):
    """The studies cannot be compared (another scene, load or parameter, one mesh only)."""


def observed_order(f1: float, f2: float, f3: float, r21: float, r32: float):
    """Celik et al.'s observed order for values ``f1`` (finest) ... ``f3`` on meshes with
    refinement ratios ``r21``, ``r32`` (> 1); ``None`` where it is not defined (no change, or
    oscillatory convergence)."""
    e21, e32 = f2 - f1, f3 - f2
    if e21 == 0.0 or e32 == 0.0:
        return None
    s = math.copysign(1.0, e32 / e21)
    if s < 0:
        return None
    p = 1.0
    for _ in range(100):
        q = math.log((r21 ** p - s) / (r32 ** p - s))
        # Celik et al. take the absolute value; a negative value means the differences do not
        # shrink with h (|e21| too large for any positive order): not converging, no order
        p_new = (math.log(abs(e32 / e21)) + q) / math.log(r21)
        if p_new <= 0.0:
            return None
        if abs(p_new - p) < 1e-10:
            break
        p = min(p_new, 20.0)
    return p_new


def estimate(values: list[float], h: list[float]) -> dict:
    """The error estimate of ``values[0]`` (the finest mesh's) from the values on meshes of
    sizes ``h`` (ascending): ``{"error", "order", "observed", "safety"}``."""
    if len(values) < 2:
        raise ConvergenceError("a mesh-error estimate needs the study on two meshes at least")
    r21 = h[1] / h[0]
    p, fs, observed = P_MIN, FS_ASSUMED, False
    if len(values) >= 3:
        po = observed_order(values[0], values[1], values[2], r21, h[2] / h[1])
        if po is not None and po >= P_MIN:  # above P_MAX: P_MAX, the wider bar
            p, fs, observed = min(po, P_MAX), FS_OBSERVED, True
    e = fs * abs(values[1] - values[0]) / (r21 ** p - 1.0)
    return {"error": e, "order": p, "observed": observed, "safety": fs}


def compare(docs: list[dict]) -> dict:
    """The comparison of the studies ``docs`` (the same study on different meshes)."""
    if len(docs) < 2:
        raise ConvergenceError("give the study on two meshes at least")
    docs = sorted(docs, key=lambda d: d["h_contact_m"] if "h_contact_m" in d else d["h_scale"])
    for d in docs[1:]:
        for key in SAME:
            if d.get(key) != docs[0].get(key):
                raise ConvergenceError(f"the studies differ in {key}: {docs[0].get(key)!r} and "
                                       f"{d.get(key)!r}")
    h = [d.get("h_contact_m") or d["h_scale"] for d in docs]
    if len(set(h)) != len(h):
        raise ConvergenceError(f"two studies on the same mesh size {h}")
    kind = docs[0]["kind"]
    par = PARAMETER[kind]
    tables = [{round(r[par], 12): r for r in d["steps"]} for d in docs]
    keys = [k for k in tables[0] if all(k in t for t in tables[1:])]
    rows = []
    for k in keys:
        row = {par: tables[0][k][par]}
        if kind == "indent":
            row["depth_fraction"] = tables[0][k]["depth_fraction"]
        jd = [t[k]["deformed_gap_min_J"] for t in tables if "deformed_gap_min_J" in t[k]]
        if jd:  # the linear material's deformed shape: inverted elements on some mesh if <= 0
            row["deformed_gap_min_J"] = min(jd)
        for q, unit in QUANTITIES[kind]:
            vals = [t[k].get(q) for t in tables]
            if any(v is None for v in vals):
                continue
            n = 3 if len(vals) >= 3 else 2
            est = estimate(vals[:n], h[:n])
            row[q] = vals[0]
            for i, v in enumerate(vals):
                row[f"{q}@h{i + 1}"] = v
            row[f"{q}_mesh_error"] = est["error"]
            row[f"{q}_order"] = est["order"] if est["observed"] else None
        rows.append(row)
    errkey = "linear_force_error" if kind == "indent" else "linear_displacement_error"
    good = [r for r in rows if errkey in r]
    # the 10 % point: over depth (indent) or force (force), and, for force, also as the
    # neo-Hookean displacement
    xs = [0.0] + [r[par] for r in good]
    err = [0.0] + [r[errkey] for r in good]
    band = [0.0] + [r[f"{errkey}_mesh_error"] for r in good]
    points = {
        "finest": crossing(xs, err),
        "earliest": crossing(xs, [a + b for a, b in zip(err, band)]),
        "latest": crossing(xs, [a - b for a, b in zip(err, band)]),
        "per_mesh": [crossing([0.0] + [t[k][par] for k in keys if errkey in t[k]],
                              [0.0] + [t[k][errkey] for k in keys if errkey in t[k]])
                     for t in tables],
    }
    if kind == "force":
        w = [0.0] + [r["displacement_neo_hookean_m"] for r in good]
        points["displacement_finest_m"] = crossing(w, err)
        points["displacement_per_mesh_m"] = [
            crossing([0.0] + [t[k]["displacement_neo_hookean_m"] for k in keys if errkey in t[k]],
                     [0.0] + [t[k][errkey] for k in keys if errkey in t[k]]) for t in tables]
    return {"scene": docs[0]["scene"], "load": docs[0]["load"], "kind": kind,
            "parameter": par, "threshold": docs[0]["threshold"], "height": docs[0]["height"],
            "probe_radius": docs[0]["probe_radius"],
            "meshes": [{"h_scale": d["h_scale"], "h_contact_m": hh, "dofs": d["dofs"],
                        "stem": f"{d['scene']}_{d['load']}{d.get('suffix', '')}",
                        "newton_failure": d.get("newton_failure"),
                        "linear_deformed_gap_failure": d.get("linear_deformed_gap_failure")}
                       for d, hh in zip(docs, h)],
            "p_range": [P_MIN, P_MAX], "safety_factors": [FS_OBSERVED, FS_ASSUMED],
            "crossing": points, "rows": rows,
            # each mesh's whole error curve (also where another mesh did not get)
            "curves": [{"x": [t[k][par] for k in t if errkey in t[k]],
                        "error": [t[k][errkey] for k in t if errkey in t[k]]} for t in tables]}


def write(result: dict, out: Path, stem: str) -> list[Path]:
    """``STEM_convergence.csv``, ``.json`` and the figure in ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    base = out / f"{stem}_convergence"
    keys = []
    for r in result["rows"]:
        keys += [k for k in r if k not in keys]
    csv_file, json_file = (base.with_name(base.name + ext) for ext in (".csv", ".json"))
    with open(csv_file, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys, lineterminator="\n")
        w.writeheader()
        for r in result["rows"]:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else ("" if v is None else v))
                        for k, v in r.items()})
    json_file.write_text(json.dumps(result, indent=1))
    from .. import chart_style as cs

    fig, data = draw(result)
    return [csv_file, json_file] + cs.save(fig, base, data)


def _styled(fn):
    from ..chart_style import styled

    return styled(fn)


#: The indent figure's effect series: (legend label, key, chart-style label).
EFFECTS = (("contact formulation (linear: linearised - deformed gap)", "contact_formulation_effect",
            "reference/linear"),
           ("nonlinearity (deformed gap: linear - neo-Hookean)", "nonlinear_effect",
            "reference/linear-deformed-gap"),
           ("total (linear reference - neo-Hookean)", "total_effect", "reference/neo-hookean"))
#: The force figure's displacement series: (legend label, key, chart-style label).
DISPLACEMENTS = (("linear P2 reference", "displacement_linear_m", "reference/linear"),
                 ("neo-Hookean P2 (dead load)", "displacement_neo_hookean_m", "reference/neo-hookean"))
#: The error panel's series: the finest mesh's error with its bars, and each mesh's curve.
ERROR_LABEL, ERROR_STYLE = "linear P2 reference's error (finest mesh)", "reference/linear"


def mesh_label(i: int, mesh: dict) -> str:
    return f"mesh h{i + 1} ({mesh['dofs']} DOFs), every point solved"


def series_styles(result: dict) -> dict:
    """{legend label: chart-style label} of every series :func:`draw` draws (the error bars'
    ends, ``LABEL -`` and ``LABEL +``, take their series' colour)."""
    out = {label: style for label, _, style in (EFFECTS if result["kind"] == "indent" else DISPLACEMENTS)}
    out[ERROR_LABEL] = ERROR_STYLE
    out.update({mesh_label(i, m): ERROR_STYLE for i, m in enumerate(result["meshes"])})
    return out


@_styled
def draw(result: dict):
    """The effects (indent) or displacements (force) with their error bars, and the linear
    reference's error with its band and the 10 % interval."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .. import chart_style as cs

    data = cs.FigureData()
    rows = result["rows"]
    kind = result["kind"]
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4.2))
    if kind == "indent":
        x = [1e3 * r["depth_m"] for r in rows]
        xlabel, xunit = "depth d (mm)", "mm"
        for label, key, style in EFFECTS:
            pts = [(xx, 100 * r[key], 100 * r[f"{key}_mesh_error"]) for xx, r in zip(x, rows) if key in r]
            _errorbars(a1, data, "effects", label, pts, style, xunit, "%")
        a1.axhline(0.0, color="0.5", linewidth=0.6)
        bad = [xx for xx, r in zip(x, rows) if r.get("deformed_gap_min_J", 1.0) <= 0.0]
        if bad:
            a1.axvspan(min(bad), max(x), facecolor="none", edgecolor="0.6", hatch="//", linewidth=0,
                       label="linear, deformed gap: inverted elements (min J <= 0)")
        a1.set_ylabel(r"effect, over $F_{nh}$")
        errkey = "linear_force_error"
    else:
        x = [r["force_N"] for r in rows]
        xlabel, xunit = "total force |F| (N)", "N"
        for label, key, style in DISPLACEMENTS:
            pts = [(xx, 1e3 * r[key], 1e3 * r[f"{key}_mesh_error"]) for xx, r in zip(x, rows) if key in r]
            _errorbars(a1, data, "displacement", label, pts, style, xunit, "mm")
        a1.set_ylabel("centre displacement w (mm)")
        errkey = "linear_displacement_error"
    a1.set_xlabel(xlabel)
    pts = [(xx, 100 * r[errkey], 100 * r[f"{errkey}_mesh_error"]) for xx, r in zip(x, rows) if errkey in r]
    _errorbars(a2, data, "error", ERROR_LABEL, pts, ERROR_STYLE, xunit, "%")
    xs_scale = 1e3 if kind == "indent" else 1.0
    for i, (m, cv) in enumerate(zip(result["meshes"], result.get("curves") or [])):
        data.plot(a2, "error", mesh_label(i, m),
                  [xs_scale * v for v in cv["x"]], [100 * v for v in cv["error"]],
                  style_label=ERROR_STYLE, x_unit=xunit, y_unit="%",
                  linestyle=("-", ":", "-.", "--")[i % 4])
    a2.set_xlabel(xlabel)
    a2.set_ylabel("linear reference's error")
    a2.set_ylim(0.0, max(a2.get_ylim()[1], 1.1 * 100 * result["threshold"]))
    thr = 100 * result["threshold"]
    cs.guide(a2, "target", y=thr, label=f"{thr:.0f} % threshold")
    c = result["crossing"]
    scale = 1e3 if kind == "indent" else 1.0
    if c["finest"] is not None:
        lo = c["earliest"] if c["earliest"] is not None else c["finest"]
        hi = c["latest"]
        span = (f"{scale * lo:.2f}-{scale * hi:.2f}" if hi is not None
                else f"{scale * lo:.2f}-(beyond)")
        a2.axvspan(scale * lo, scale * (hi if hi is not None else max(x)), color="0.85", zorder=0,
                   label=f"10 % crossing {scale * c['finest']:.2f} {xunit} ({span})")
    if kind == "indent":
        cs.percent_axis(a1, "y", decimals=1)
    cs.percent_axis(a2, "y", decimals=0)
    for ax in (a1, a2):
        cs.linear_minor(ax)
        ax.grid(alpha=0.3, which="major")
    meshes = ", ".join(f"{m['dofs']}" for m in result["meshes"])
    fig.suptitle(f"{result['scene']} / {result['load']}: mesh error of the linear-nonlinear "
                 f"difference (DOFs {meshes}; bars: GCI of the finest mesh)")
    fig.tight_layout()
    for ax in (a1, a2):
        cs.legend_outside(ax, "below", ncol=1)
    return fig, data


def _errorbars(ax, data, panel, label, pts, style, x_unit, y_unit) -> None:
    """The series ``pts`` = [(x, y, e)] with error bars of half-width e; the bars' ends are
    recorded in the figure CSV as the series ``LABEL -`` and ``LABEL +``."""
    from .. import chart_style as cs

    if not pts:
        return
    xs, ys, es = zip(*pts)
    kw = cs.mpl_style(style)
    data.plot(ax, panel, label, xs, ys, style_label=style, x_unit=x_unit, y_unit=y_unit)
    bars = ax.errorbar(xs, ys, yerr=es, fmt="none", ecolor=kw["color"], elinewidth=1.0, capsize=3)
    lower, upper = bars.lines[1]  # the caps: at y - e and y + e
    for cap, sign, name in ((lower, -1, "-"), (upper, 1, "+")):
        cap.set_gid(f"series:{panel}:{label} {name}")
        cap.set_color(kw["color"])
        for a, b, e in pts:
            data.rows.append(data._row(panel, f"{label} {name}", a, b + sign * e, b + sign * e, 0,
                                       x_unit, y_unit))


def _v(row: dict, key: str) -> str:
    return f"{row[key]:.4g}" if key in row else ""


def _pm(row: dict, key: str, scale: float, digits: int, unit: str = "") -> str:
    if key not in row:
        return ""
    v, e = scale * row[key], scale * row[f"{key}_mesh_error"]
    order = row.get(f"{key}_order")
    return f"{v:+.{digits}f} ± {e:.{digits}f}{unit}" + (f" (p {order:.1f})" if order else "")


def markdown(result: dict) -> str:
    """The comparison as a Markdown table (finest-mesh values ± their error estimates, the
    observed order p where three meshes gave one) and its 10 % point."""
    rows, c, kind = result["rows"], result["crossing"], result["kind"]
    meshes = "; ".join(f"h{i + 1}: --h-scale {m['h_scale']:g}, h_c = {1e3 * m['h_contact_m']:.3g} mm, "
                       f"{m['dofs']} DOFs" for i, m in enumerate(result["meshes"]))
    out = [f"Meshes ({meshes}). Values on h1 ± the error estimate (GCI); p = observed order"
           + ("; min J: the smallest over the meshes (<= 0: the linear material's deformed shape "
              "has inverted elements, its gap is measured on a shape no body takes)" if kind == "indent"
              else "") + ".", ""]
    if kind == "indent":
        R = result["probe_radius"]
        out += ["| depth (mm) | d / r | F linear (N) | F linear, deformed gap (N) | F neo-Hookean (N) "
                "| contact formulation | nonlinearity | total = linear error, signed "
                "| min J, linear with deformed gap |",
                "|---|---|---|---|---|---|---|---|---|"]
        for r in rows:
            out.append(f"| {1e3 * r['depth_m']:.2f} | {r['depth_m'] / R:.2f} | "
                       f"{_v(r, 'force_linear_N')} | {_v(r, 'force_linear_deformed_gap_N')} | "
                       f"{_v(r, 'force_neo_hookean_N')} | "
                       f"{_pm(r, 'contact_formulation_effect', 100, 2, ' %')} | "
                       f"{_pm(r, 'nonlinear_effect', 100, 2, ' %')} | {_pm(r, 'total_effect', 100, 2, ' %')} | "
                       f"{_v(r, 'deformed_gap_min_J')} |")
        unit, scale = "mm", 1e3
    else:
        out += ["| force (N) | w linear (mm) | w neo-Hookean (mm) | linear error |", "|---|---|---|---|"]
        for r in rows:
            out.append(f"| {r['force_N']:.4g} | {_pm(r, 'displacement_linear_m', 1e3, 4)} | "
                       f"{_pm(r, 'displacement_neo_hookean_m', 1e3, 4)} | "
                       f"{_pm(r, 'linear_displacement_error', 100, 2, ' %')} |")
        unit, scale = "N", 1.0

    def fmt(x):
        return "beyond the last point" if x is None else f"{scale * x:.2f} {unit}"

    out += ["", f"10 % crossing on h1: {fmt(c['finest'])} (interval {fmt(c['earliest'])} to "
                f"{fmt(c['latest'])}); per mesh: " + ", ".join(fmt(x) for x in c["per_mesh"]) + "."]
    if kind == "force" and c.get("displacement_finest_m") is not None:
        out[-1] += (f" As the neo-Hookean centre displacement: {1e3 * c['displacement_finest_m']:.2f} mm on "
                    f"h1; per mesh " + ", ".join("-" if x is None else f"{1e3 * x:.2f} mm"
                                                 for x in c["displacement_per_mesh_m"]) + ".")
    return "\n".join(out)


def main(paths: list[str], out: str, log=print) -> int:
    docs = []
    for p in paths:
        try:
            docs.append(json.loads(Path(p).read_text()))
        except (OSError, json.JSONDecodeError) as e:
            raise ConvergenceError(f"{p}: {e}") from e
    result = compare(docs)
    finest = result["meshes"][0]["stem"]
    written = write(result, Path(out), finest)
    log("wrote " + ", ".join(str(p) for p in written))
    log(markdown(result))
    return 0

"""The grid convergence index of the large-deformation study
(fem_reference.large_deformation.study_convergence) on values of known convergence, and its
refusals."""

import math

import pytest

from fem_reference.large_deformation import study_convergence as sc


def _doc(h, depths, err, **over):
    doc = {"scene": "box", "load": "indent_center", "kind": "indent", "young": 3e6,
           "poisson": 0.47, "probe_radius": 0.005, "penalty_factor": 1e3, "probe_shape": "sphere",
           "threshold": 0.10, "height": 0.06, "h_scale": h, "h_contact_m": h * 1e-4,
           "dofs": int(1e5 / h ** 3), "suffix": f"_h{h:g}",
           "steps": [{"depth_m": d, "depth_fraction": d / 0.06, "linear_force_error": e,
                      "total_effect": e, "contact_formulation_effect": 0.3 * e,
                      "nonlinear_effect": 0.7 * e, "force_neo_hookean_N": 1e4 * d,
                      "force_linear_N": 1e4 * d * (1 + e),
                      "force_linear_deformed_gap_N": 1e4 * d * (1 + 0.7 * e)}
                     for d, e in zip(depths, err)]}
    doc.update(over)
    return doc


def test_observed_order_and_estimate_recover_a_known_convergence():
    """phi(h) = phi0 + C h^p on h = 1, 1.5, 2.25 x h0 (p = 2) and on h = 1, 1.5, 2 (unequal
    ratios, p = 1.5): the observed order is p to 1e-8, and the estimate is 1.25 x the finest
    value's true error (it bounds it)."""
    for hs, p in (((1.0, 1.5, 2.25), 2.0), ((1.0, 1.5, 2.0), 1.5), ((1.0, 1.5, 2.0), 1.2)):
        phi0, C = 0.08, 0.01
        vals = [phi0 + C * h ** p for h in hs]
        po = sc.observed_order(*vals, hs[1] / hs[0], hs[2] / hs[1])
        est = sc.estimate(vals, list(hs))
        true = abs(vals[0] - phi0)
        print(f"\nh {hs}, p = {p}: observed {po:.10f}; estimate {est['error']:.6e} against the "
              f"true error {true:.6e} (ratio {est['error'] / true:.6f}, expected 1.25)")
        assert abs(po - p) <= 1e-8
        assert est["observed"] and est["safety"] == 1.25
        assert abs(est["error"] / true - 1.25) <= 1e-8


def test_oscillating_or_two_mesh_values_get_the_wide_bar():
    """Without a monotone triple converging at least at P_MIN the order is not observed:
    F_s = 3 and p = P_MIN."""
    two = sc.estimate([1.0, 1.1], [1.0, 1.5])
    osc = sc.estimate([1.0, 1.1, 1.05], [1.0, 1.5, 2.25])
    slow = sc.estimate([1.0, 1.1, 1.2], [1.0, 1.5, 2.25])  # observed order 0 < P_MIN
    # the differences grow as h shrinks (the 6.3 mm total of the box: 9.175, 9.125, 9.106 %)
    growing = sc.estimate([9.175, 9.125, 9.106], [0.469, 0.625, 0.9375])
    assert sc.observed_order(9.175, 9.125, 9.106, 0.625 / 0.469, 0.9375 / 0.625) is None
    expected = 3.0 * 0.1 / (1.5 ** sc.P_MIN - 1.0)
    print(f"\ntwo meshes {two['error']:.6g}, oscillating {osc['error']:.6g}, expected {expected:.6g}")
    for e in (two, osc, slow):
        assert not e["observed"] and e["safety"] == 3.0 and e["order"] == sc.P_MIN
        assert math.isclose(e["error"], expected, rel_tol=1e-12)
    assert not growing["observed"] and growing["safety"] == 3.0
    with pytest.raises(sc.ConvergenceError):
        sc.estimate([1.0], [1.0])


def test_compare_gives_the_crossing_with_its_interval():
    """Errors converging as h^2 to a line through 10 % at 6 mm: the finest mesh's crossing is
    inside [earliest, latest], which contains the converged crossing (6 mm)."""
    depths = [0.002 * i for i in range(1, 6)]
    exact = [d / 0.06 for d in depths]  # 10 % at 6 mm
    docs = [_doc(h, depths, [e * (1 - 0.02 * h ** 2) for e in exact]) for h in (1.0, 1.5, 2.25)]
    r = sc.compare(list(reversed(docs)))
    c = r["crossing"]
    print(f"\ncrossing finest {c['finest']:.6f} m, interval {c['earliest']:.6f}-{c['latest']:.6f} m, "
          f"per mesh {c['per_mesh']}")
    assert [m["h_scale"] for m in r["meshes"]] == [1.0, 1.5, 2.25]
    assert c["earliest"] <= 0.006 <= c["latest"]
    assert c["earliest"] <= c["finest"] <= c["latest"]
    assert c["per_mesh"][0] < c["per_mesh"][1] < c["per_mesh"][2]
    for row in r["rows"]:
        assert row["linear_force_error_order"] == pytest.approx(2.0, abs=1e-6)


def test_compare_refuses_studies_that_are_not_the_same_study():
    depths = [0.001, 0.002]
    a = _doc(1.0, depths, [0.01, 0.02])
    with pytest.raises(sc.ConvergenceError, match="poisson"):
        sc.compare([a, _doc(2.0, depths, [0.01, 0.02], poisson=0.3)])
    with pytest.raises(sc.ConvergenceError, match="same mesh"):
        sc.compare([a, _doc(1.0, depths, [0.01, 0.02])])
    with pytest.raises(sc.ConvergenceError, match="two meshes"):
        sc.compare([a])


def test_write_and_replot(tmp_path):
    """The comparison's CSV, JSON, figure files and figure CSV are written under the finest
    study's whole stem; the figure CSV holds the error bars' ends."""
    from fem_reference import chart_style as cs

    depths = [0.002 * i for i in range(1, 4)]
    docs = [_doc(h, depths, [0.03 * i * (1 + 0.01 * h) for i in range(1, 4)]) for h in (1.0, 2.0)]
    written = sc.write(sc.compare(docs), tmp_path, "box_indent_center_h1.5")
    for p in written:  # a stem with a dot (h1.5) keeps its whole name
        assert p.stat().st_size > 0, p
        assert p.name.startswith("box_indent_center_h1.5_convergence"), p
    assert len(written) == 6
    rows = cs.read_csv(tmp_path / "box_indent_center_h1.5_convergence_figure.csv")
    series = {r["series"] for r in rows}
    assert "total (linear reference - neo-Hookean) +" in series


def test_markdown_table_states_values_with_their_bars():
    depths = [0.002 * i for i in range(1, 4)]
    docs = [_doc(h, depths, [0.04 * i * (1 + 0.01 * h) for i in range(1, 4)]) for h in (1.0, 2.0)]
    text = sc.markdown(sc.compare(docs))
    print("\n" + text)
    assert text.count("\n| ") == 4  # header separator and three depths
    assert "±" in text and "10 % crossing on h1" in text


def test_an_order_above_p_max_is_capped_and_the_bar_widens():
    """phi0 + C h^3 (observed 3 > P_MAX = 2): the estimate uses P_MAX, a wider bar than the
    observed order would give, and still bounds the true error."""
    hs, phi0, C = (1.0, 1.5, 2.25), 0.05, 0.01
    vals = [phi0 + C * h ** 3 for h in hs]
    est = sc.estimate(vals, list(hs))
    true = abs(vals[0] - phi0)
    print(f"\nobserved {sc.observed_order(*vals, 1.5, 1.5):.6f}, used {est['order']}, estimate "
          f"{est['error']:.4e} against the true error {true:.4e}")
    assert est["order"] == sc.P_MAX and est["observed"]
    assert est["error"] > 1.25 * true

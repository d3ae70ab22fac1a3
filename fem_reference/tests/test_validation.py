"""Validation of the reference solver against closed-form solutions (``fem_reference.validation``).

Each test runs one case, prints what it measured (visible with ``pytest -s`` or ``-rA``) and
asserts the bound stated in the case's module docstring. Run from ``fem_reference/``:
``python -m pytest tests/test_validation.py -s``.
"""

from __future__ import annotations

import pytest

from fem_reference.validation import cantilever, curved_bar, hertz, lame


def report(name: str, result: dict, keys) -> str:
    text = f"{name}: " + ", ".join(
        f"{k}={result[k]:.4g}" if isinstance(result[k], float) else f"{k}={result[k]}" for k in keys)
    print(text)
    return text


@pytest.mark.parametrize("poisson", [0.3, 0.47])
def test_lame_cylinder_radial_displacement(poisson):
    r = lame.run(poisson)
    msg = report(f"lame nu={poisson}", r, ["ur_inner", "ur_inner_exact", "err_inner", "ur_outer",
                                          "ur_outer_exact", "err_outer", "nodes", "dofs", "seconds"])
    assert r["err_inner"] < lame.BOUND, msg
    assert r["err_outer"] < lame.BOUND, msg


def test_lame_cylinder_converges_at_p2_rate():
    c = lame.convergence()
    msg = f"lame L2 errors {c['l2_errors']} on {c['nodes']} nodes: order {c['order']:.3f}"
    print(msg)
    assert abs(c["order"] - lame.ORDER) <= lame.ORDER_TOL, msg
    errors = c["l2_errors"]
    assert all(e1 < e0 for e0, e1 in zip(errors, errors[1:])), msg


@pytest.mark.parametrize("poisson", [0.3, 0.47])
def test_curved_bar_end_deflection(poisson):
    r = curved_bar.run(poisson)
    msg = report(f"curved bar nu={poisson}", r, ["deflection", "exact", "error", "spread",
                                                "hoop_inner", "hoop_inner_exact", "hoop_outer",
                                                "hoop_outer_exact", "hoop_error", "nodes", "dofs",
                                                "seconds"])
    assert r["applied_force"] == pytest.approx(r["expected_force"], rel=1e-9), msg
    assert r["error"] < curved_bar.BOUND, msg


@pytest.mark.parametrize("poisson", [0.3, 0.47])
def test_cantilever_tip_deflection(poisson):
    r = cantilever.run(poisson)
    msg = report(f"cantilever nu={poisson}", r, ["relative_deflection", "relative_exact", "error",
                                                "tip_centroid", "tip_exact", "raw_error", "nodes",
                                                "dofs", "seconds"])
    assert r["section_area_error"] < 1e-9, msg
    assert r["error"] < cantilever.BOUND, msg


HERTZ_KEYS = ["force", "force_exact", "error", "contact_radius", "contact_radius_exact",
              "contact_radius_error", "active_nodes", "active_set_iterations", "nodes", "dofs",
              "seconds"]


def test_hertz_force_and_block_size_effect():
    """nu = 0.3 on the default 100a block and on a 50a block (the finite-size effect)."""
    s = hertz.finite_block(0.3)
    msg = report("hertz nu=0.3 block 100a", s["large"], HERTZ_KEYS)
    msg += "; " + report("hertz nu=0.3 block 50a", s["small"], HERTZ_KEYS)
    msg += "; " + report("hertz nu=0.3 extrapolated", s, ["force_infinite", "error_infinite",
                                                         "size_effect"])
    assert s["large"]["error"] < hertz.BOUND, msg
    # a bonded layer is stiffer than the half-space, the more so the thinner it is
    assert s["small"]["force"] > s["large"]["force"] > s["large"]["force_exact"], msg
    assert s["error_infinite"] < hertz.BOUND, msg


def test_hertz_force_rubber():
    r = hertz.run(0.47)
    msg = report("hertz nu=0.47", r, HERTZ_KEYS)
    assert r["error"] < hertz.BOUND, msg

"""Locking: P1 tetrahedra lock as nu -> 1/2, the reference's P2 does not (much).

Lamé's cylinder (``fem_reference/locking.py``) on a coarse mesh, h = (b - a)/4 (about 3300 P2
DOFs). Run from the repository root:
``PYTHONPATH=fem_reference python -m pytest fem_reference/tests/test_locking.py -s``.
"""

from fem_reference import locking
from fem_reference.validation import lame

H = (lame.OUTER - lame.INNER) / 4.0
#: |P2 error| of the mean inner u_r at nu = 0.47 on the coarse mesh (measured 0.08 %).
P2_BOUND_047 = 3e-3
#: P1 must be at least this many times worse at nu = 0.499 than at nu = 0.3 (measured 19x).
P1_GROWTH = 5.0


def test_p1_locks_p2_does_not():
    res = {nu: (locking.p1_lame(nu, H)["error"], locking.p2_lame(nu, H)["error"])
           for nu in (0.3, 0.47, 0.499)}
    print()
    for nu, (e1, e2) in res.items():
        print(f"nu = {nu}: P1 error {e1:+.2%}, P2 error {e2:+.3%}")
    e1_03, e2_03 = res[0.3]
    e1_047, e2_047 = res[0.47]
    e1_0499, e2_0499 = res[0.499]
    assert abs(e2_047) < P2_BOUND_047
    assert abs(e1_0499) > P1_GROWTH * abs(e1_03)
    assert abs(e1_03) < abs(e1_047) < abs(e1_0499)
    # P1 is too stiff (negative error): locking, not a sign slip
    assert e1_0499 < 0
    # and P2 stays far below P1 at nu = 0.499
    assert abs(e2_0499) < 0.05 * abs(e1_0499)


def test_refinement_shows_locking_as_a_lost_convergence_rate():
    """The study with refinement on the coarse mesh h = (b-a)/4: P1's observed order between
    h/2 and h/4 drops as nu -> 1/2 (locking: the error's constant grows with lambda / mu, so
    the asymptotic rate is reached only on finer meshes), by at least ORDER_DROP; P2 still
    converges at nu = 0.499 (observed order above P2_MIN_ORDER)."""
    doc = locking.study(nus=(0.3, 0.499), h=H, log=print)
    by = {r["poisson"]: r for r in doc["rows"]}
    for nu, r in by.items():
        print(f"nu = {nu}: P1 order {r['p1_order']:.2f} (h/2 -> h/4), P2 order {r['p2_order']:.2f} (h -> h/2)")
    print(f"bounds: P1 order drop >= {ORDER_DROP}, P2 order at 0.499 > {P2_MIN_ORDER}")
    assert by[0.3]["p1_order"] - by[0.499]["p1_order"] >= ORDER_DROP
    assert by[0.499]["p2_order"] > P2_MIN_ORDER
    assert locking.order(0.04, 0.01) == 2.0 and locking.order(0.0, 0.01) is None


#: Locking's signature in P1's observed order, 0.3 against 0.499, and P2's least order.
ORDER_DROP = 0.3
P2_MIN_ORDER = 1.0

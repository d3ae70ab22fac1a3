r"""The small-strain linear-elastic material in the interface of
:class:`fem_reference.large_deformation.neo_hookean.NeoHookean`, so that the large-deformation solver
(:class:`fem_reference.large_deformation.hyperelastic.Hyperelastic` with :mod:`fem_reference.large_deformation.sphere_contact`)
can solve the *linear* material with the sphere's gap taken in the deformed shape.

Material law (Hooke's, SI units): with the displacement gradient :math:`H = \nabla u` and the
small strain :math:`\varepsilon = (H + H^T)/2`, the energy density (J/m^3)

.. math:: \psi = \frac{\lambda}{2} (\mathrm{tr}\,\varepsilon)^2 + \mu\,\varepsilon:\varepsilon,

the stress (Pa) :math:`P = \partial\psi/\partial H = \lambda\,\mathrm{tr}(\varepsilon)\,I + 2\mu\,\varepsilon`
and the constant tangent (Pa)
:math:`\mathbb A_{iJkL} = \lambda\,\delta_{iJ}\delta_{kL} + \mu(\delta_{ik}\delta_{JL} + \delta_{iL}\delta_{Jk})`,
with the Lamé parameters :math:`\lambda = E\nu/((1+\nu)(1-2\nu))`, :math:`\mu = E/(2(1+\nu))`
of the scene's :math:`E` (Pa) and :math:`\nu`. This is the tangent of
:class:`~fem_reference.large_deformation.neo_hookean.NeoHookean` at :math:`H = 0`, so the assembled stiffness is
the linear reference's (:mod:`fem_reference.elasticity`); with a fixed contact set the problem
is linear and Newton converges in one step. Small strain has no inversion: ``J`` is
:math:`\det(I + H)` for the record only, never refused.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from skfem.models.elasticity import lame_parameters

from .neo_hookean import _det


@dataclass(frozen=True)
class SmallStrain:
    """Hooke's law (see the module docstring).

    Parameters
    ----------
    young : float
        Young's modulus E (Pa).
    poisson : float
        Poisson's ratio nu, in (-1, 0.5).
    """

    young: float
    poisson: float

    @property
    def lame(self) -> tuple[float, float]:
        """(lambda, mu) (Pa), by scikit-fem's ``lame_parameters`` as the linear reference's."""
        return lame_parameters(self.young, self.poisson)

    def _strain(self, H):
        return 0.5 * (H + np.swapaxes(H, 0, 1))

    def energy(self, H: np.ndarray) -> np.ndarray:
        """Energy density psi (J/m^3) at displacement gradients ``H`` (3, 3, ...)."""
        lam, mu = self.lame
        eps = self._strain(H)
        tr = eps[0, 0] + eps[1, 1] + eps[2, 2]
        return 0.5 * lam * tr ** 2 + mu * np.einsum("ij...,ij...->...", eps, eps)

    def stress(self, H: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Stress (Pa) at displacement gradients ``H`` (3, 3, ...), and det(I + H)."""
        lam, mu = self.lame
        eps = self._strain(H)
        tr = eps[0, 0] + eps[1, 1] + eps[2, 2]
        eye = np.eye(3).reshape((3, 3) + (1,) * (H.ndim - 2))
        J = _det(H + eye)
        return lam * tr * eye + 2.0 * mu * eps, J

    def tangent(self, H: np.ndarray):
        """Stress (Pa), the constant tangent A_iJkL (Pa), shape (3, 3, 3, 3, ...), and
        det(I + H), at displacement gradients ``H`` (3, 3, ...)."""
        lam, mu = self.lame
        P, J = self.stress(H)
        d = np.eye(3)
        A = (lam * np.einsum("iJ,kL->iJkL", d, d) + mu * (np.einsum("ik,JL->iJkL", d, d) + np.einsum("iL,Jk->iJkL", d, d)))
        A = np.broadcast_to(A.reshape((3, 3, 3, 3) + (1,) * (H.ndim - 2)), (3, 3, 3, 3) + H.shape[2:])
        return P, A, J

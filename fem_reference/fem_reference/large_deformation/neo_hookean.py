r"""The compressible neo-Hookean material of the large-deformation reference
(:mod:`fem_reference.large_deformation.hyperelastic`), SI units.

Material law
    :math:`F = I + \nabla u` (the deformation gradient, gradients in the reference
    configuration), :math:`J = \det F`. The stored energy per unit *reference* volume (J/m^3)
    is the compressible neo-Hookean one of scikit-fem's example ``ex43`` ("Hyperelasticity",
    ``docs/examples/ex43.py``):

    .. math:: \psi(F) = \frac{\mu}{2}\,(\mathrm{tr}(F^T F) - 3) - \mu \ln J
              + \frac{\lambda}{2} (\ln J)^2,

    first Piola-Kirchhoff stress (Pa)
    :math:`P = \partial\psi/\partial F = \mu (F - F^{-T}) + \lambda \ln J\,F^{-T}` and tangent
    (Pa)

    .. math:: \mathbb A_{iJkL} = \frac{\partial P_{iJ}}{\partial F_{kL}}
              = \mu\,\delta_{ik}\delta_{JL} + (\mu - \lambda \ln J)\,F^{-1}_{Li} F^{-1}_{Jk}
              + \lambda\,F^{-1}_{Ji} F^{-1}_{Lk}.

    At :math:`F = I` this is Hooke's law with the Lamé parameters
    :math:`\lambda = E\nu/((1+\nu)(1-2\nu))`, :math:`\mu = E/(2(1+\nu))` (Pa) of the scene's
    :math:`E` (Pa) and :math:`\nu`, so the solution agrees with the linear reference
    (:mod:`fem_reference.elasticity`) to first order in the load
    (``tests/test_hyperelastic.py`` measures it).

    Every function takes the displacement gradient :math:`H = F - I` rather than :math:`F`,
    so that the small-strain stress carries no round-off floor (the note in :class:`NeoHookean`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from skfem.models.elasticity import lame_parameters


@dataclass(frozen=True)
class NeoHookean:
    """The compressible neo-Hookean material of scikit-fem's ex43 (see the module docstring).

    Parameters
    ----------
    young : float
        Young's modulus E (Pa) of the small-strain limit.
    poisson : float
        Poisson's ratio nu of the small-strain limit, in (-1, 0.5).
    """

    young: float
    poisson: float

    @property
    def lame(self) -> tuple[float, float]:
        """(lambda, mu) (Pa), by scikit-fem's ``lame_parameters`` as the linear reference's."""
        return lame_parameters(self.young, self.poisson)

    # Every function takes the displacement gradient H = F - I, not F: at small strain the
    # stress is a difference of O(1) terms (F - F^-T, ln J), and forming F first would leave
    # a round-off floor of about (lambda + mu) eps / |H| in the residual (1e-7 relative at
    # 0.01 % of the scenes' loads). With H, F - F^-T = H + H^T F^-T,
    # J - 1 = tr H + ((tr H)^2 - tr H^2) / 2 + det H and ln J = log1p(J - 1) are accurate.

    def energy(self, H: np.ndarray) -> np.ndarray:
        """Stored energy density psi (J/m^3) at displacement gradients ``H`` (3, 3, ...)."""
        lam, mu = self.lame
        trH, q, dH = _invariants(H)
        jm1 = trH + q + dH
        lnJ = np.log1p(jm1)
        # psi = mu (tr H + H:H / 2 - ln J) + lam/2 ln^2 J, with
        # tr H - ln J = -(q + det H) + (x - log1p(x)), x = J - 1
        x_minus_log = np.where(np.abs(jm1) < 1e-3,
                               jm1 ** 2 / 2 - jm1 ** 3 / 3 + jm1 ** 4 / 4 - jm1 ** 5 / 5,
                               jm1 - lnJ)
        HH = np.einsum("ij...,ij...->...", H, H)
        return mu * (0.5 * HH - q - dH + x_minus_log) + 0.5 * lam * lnJ ** 2

    def stress(self, H: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """First Piola-Kirchhoff stress P (Pa) at displacement gradients ``H`` (3, 3, ...),
        and J; raises ``InvertedElement`` where J <= 0."""
        lam, mu = self.lame
        P, J, _ = self._stress(H)
        return P, J

    def _stress(self, H):
        lam, mu = self.lame
        trH, q, dH = _invariants(H)
        jm1 = trH + q + dH
        J = 1.0 + jm1
        if np.any(~(J > 0.0)):
            raise InvertedElement(float(np.nanmin(J)))
        F = H + np.eye(3).reshape((3, 3) + (1,) * (H.ndim - 2))
        Finv = _inv(F)
        FinvT = np.swapaxes(Finv, 0, 1)
        lnJ = np.log1p(jm1)
        HtFinvT = np.einsum("ki...,kj...->ij...", H, FinvT)  # H^T F^-T
        return mu * (H + HtFinvT) + lam * lnJ * FinvT, J, (Finv, lnJ)

    def tangent(self, H: np.ndarray):
        """P (Pa), the tangent A_iJkL (Pa), shape (3, 3, 3, 3, ...), and J, at displacement
        gradients ``H`` (3, 3, ...)."""
        lam, mu = self.lame
        P, J, (Finv, lnJ) = self._stress(H)
        d = np.eye(3)
        extra = (1,) * (H.ndim - 2)
        A = (mu * np.einsum("ik,JL->iJkL", d, d).reshape((3, 3, 3, 3) + extra)
             + (mu - lam * lnJ) * np.einsum("Li...,Jk...->iJkL...", Finv, Finv)
             + lam * np.einsum("Ji...,Lk...->iJkL...", Finv, Finv))
        return P, A, J


def _invariants(H):
    """tr H, ((tr H)^2 - tr(H^2)) / 2 and det H of ``H`` (3, 3, ...): J = 1 + their sum."""
    trH = H[0, 0] + H[1, 1] + H[2, 2]
    trH2 = np.einsum("ij...,ji...->...", H, H)
    return trH, 0.5 * (trH * trH - trH2), _det(H)


class InvertedElement(ArithmeticError):
    """An element's J <= 0 (an inverted quadrature point)."""

    def __init__(self, jmin: float):
        super().__init__(f"deformation gradient with J = {jmin:.3g} <= 0")
        self.jmin = jmin


def _det(F):
    return (F[0, 0] * (F[1, 1] * F[2, 2] - F[1, 2] * F[2, 1])
            - F[0, 1] * (F[1, 0] * F[2, 2] - F[1, 2] * F[2, 0])
            + F[0, 2] * (F[1, 0] * F[2, 1] - F[1, 1] * F[2, 0]))


def _inv(F):
    """Inverse of every 3x3 matrix of ``F`` (3, 3, ...)."""
    inv = np.linalg.inv(np.moveaxis(F, (0, 1), (-2, -1)))
    return np.moveaxis(inv, (-2, -1), (0, 1))

"""Mass properties of the tail in three dimensions: the inertia tensor about the centre of gravity.

Body axes (x forward along the chord, y right, z down; the tail frame's x aft and z up turned half a
turn about y). The tensor is

    I = [[ I_x,   0,  -I_xz],
         [  0,   I_y,   0  ],
         [-I_xz,  0,   I_z ]],   I_xz = integral of x z dm (body axes),

the tail being symmetric about its x-z plane (I_xy = I_yz = 0).

**Default.** The same mass model as :func:`tailglide.flight.setup.default_inertia_kg_m2` (which
gives I_y, so both models fly the same pitch inertia): the two sections as thin uniform plates,
chord c by span b, of half the mass each, centred at their mid-chord points; the side plates carry
no mass. About its own centre a plate has c^2/12 (pitch), b^2/12 (roll) and (b^2 + c^2)/12 (yaw)
per unit mass; the parallel-axis theorem moves each to the cg, with (dx, dz) the plate centre minus
the cg in the tail frame:

    I_x = sum m_i (b^2/12 + dz^2),   I_y = sum m_i (c^2/12 + dx^2 + dz^2),
    I_z = sum m_i ((b^2 + c^2)/12 + dx^2),   I_xz = sum m_i dx dz   ((-dx)(-dz) in body axes).

The plates have no thickness, so I_x + I_y = I_z would hold for one plate at the cg; a body of
real sections has slightly larger I_x and I_y. Give ``mass.ix_kg_m2``, ``mass.iz_kg_m2`` and
``mass.ixz_kg_m2`` (and ``mass.iy_kg_m2``) for measured values.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tailglide.errors import ScenarioError
from tailglide.geometry import DuctedTail


@dataclass(frozen=True)
class Inertia:
    """Principal-plane inertia about the centre of gravity [kg m^2] (body axes)."""

    ix_kg_m2: float
    iy_kg_m2: float
    iz_kg_m2: float
    ixz_kg_m2: float = 0.0

    @property
    def tensor(self) -> np.ndarray:
        """The 3 x 3 tensor [kg m^2] (off-diagonal -I_xz)."""
        return np.array([[self.ix_kg_m2, 0.0, -self.ixz_kg_m2], [0.0, self.iy_kg_m2, 0.0],
                         [-self.ixz_kg_m2, 0.0, self.iz_kg_m2]])

    def check(self, where: str = "mass") -> "Inertia":
        """Raise :class:`~tailglide.errors.ScenarioError` unless the tensor is positive definite
        (I_x, I_y, I_z > 0 and I_x I_z > I_xz^2) and obeys the triangle inequalities of a real
        body (each principal moment at most the sum of the other two)."""
        ix, iy, iz, ixz = self.ix_kg_m2, self.iy_kg_m2, self.iz_kg_m2, self.ixz_kg_m2
        values = f"ix_kg_m2 = {ix:.6g}, iy_kg_m2 = {iy:.6g}, iz_kg_m2 = {iz:.6g}, ixz_kg_m2 = {ixz:.6g}"
        if not all(np.isfinite([ix, iy, iz, ixz])):
            raise ScenarioError(f"{where}: {values}: allowed: finite values")
        if not (ix > 0 and iy > 0 and iz > 0 and ix * iz - ixz * ixz > 0):
            raise ScenarioError(f"{where}: {values}: the inertia tensor is not positive definite; allowed: "
                                "ix_kg_m2, iy_kg_m2, iz_kg_m2 > 0 and ix_kg_m2 * iz_kg_m2 > ixz_kg_m2^2")
        principal = np.linalg.eigvalsh(self.tensor)
        slack = 1e-9 * principal.sum()
        if principal[2] > principal[0] + principal[1] + slack:
            raise ScenarioError(f"{where}: {values}: principal moments {', '.join(f'{p:.6g}' for p in principal)} "
                                "kg m^2 break the triangle inequality (the largest exceeds the sum of the other "
                                "two), which no real body does; allowed: a physical inertia tensor")
        return self


def default_inertia(tail: DuctedTail, mass_kg: float, cg_m: tuple[float, float]) -> Inertia:
    """The default tensor of the module docstring for ``tail`` of ``mass_kg`` with its centre of
    gravity at ``cg_m`` (x, z in the tail frame) [kg m^2]."""
    mid = tail.leading_edges_m() + np.array([0.5 * tail.chord_m, 0.0])
    d = mid - np.asarray(cg_m, dtype=float)
    m = 0.5 * mass_kg
    b2, c2 = tail.span_m**2, tail.chord_m**2
    ix = float(np.sum(m * (b2 / 12.0 + d[:, 1] ** 2)))
    iy = float(np.sum(m * (c2 / 12.0 + d[:, 0] ** 2 + d[:, 1] ** 2)))
    iz = float(np.sum(m * ((b2 + c2) / 12.0 + d[:, 0] ** 2)))
    ixz = float(np.sum(m * d[:, 0] * d[:, 1]))
    return Inertia(ix, iy, iz, ixz)


def scenario_inertia(scenario, cg_m: tuple[float, float], iy_kg_m2: float) -> Inertia:
    """The scenario's tensor: the defaults of :func:`default_inertia` with ``iy_kg_m2`` (the 3-DOF
    model's pitch inertia) and the ``mass.ix_kg_m2``, ``mass.iz_kg_m2``, ``mass.ixz_kg_m2``
    overrides; checked by :meth:`Inertia.check`."""
    mass = scenario.mass
    base = default_inertia(scenario.shape.tail(), mass.mass_kg, cg_m)
    inertia = Inertia(
        ix_kg_m2=float(mass.ix_kg_m2) if mass.ix_kg_m2 is not None else base.ix_kg_m2,
        iy_kg_m2=float(iy_kg_m2),
        iz_kg_m2=float(mass.iz_kg_m2) if mass.iz_kg_m2 is not None else base.iz_kg_m2,
        ixz_kg_m2=float(mass.ixz_kg_m2) if mass.ixz_kg_m2 is not None else base.ixz_kg_m2,
    )
    return inertia.check(f"scenario {scenario.name!r}, [mass]")

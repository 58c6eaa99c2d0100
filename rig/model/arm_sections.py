"""The control arms' lumped joints from beam sections of a glass-filled nylon arm: what each
compliant joint of corner.xml would be if the arm were a real moulded part.

The seed gives the arms' masses only; the sections (`SECTIONS`: open channels, chosen) and the
modulus (30 % glass-filled PA6, conditioned) are what a 1/5-scale arm could have. Each joint gets
the stiffness of the beam it stands for (`section_joint_stiffness`), so a what-if study can set
the arms to their material values instead of the fitted ones.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = [
    "E_PA",
    "G_PA",
    "DENSITY_KG_PER_M3",
    "Channel",
    "SECTIONS",
    "section_joint_stiffness",
]

#: 30 % glass-filled PA6, conditioned (datasheets: 5-7 GPa), Poisson 0.38.
E_PA = 5.5e9
G_PA = E_PA / (2 * (1 + 0.38))
DENSITY_KG_PER_M3 = 1360.0


@dataclass(frozen=True)
class Channel:
    """An open channel (a flange and two webs, the ribbed shape of a moulded arm): flange width
    ``width_m``, depth ``depth_m``, wall ``wall_m``."""

    width_m: float
    depth_m: float
    wall_m: float

    def area_m2(self) -> float:
        return self.width_m * self.wall_m + 2 * (self.depth_m - self.wall_m) * self.wall_m

    def second_moments_m4(self) -> tuple[float, float]:
        """(about the horizontal axis: vertical bending, about the vertical axis: in-plane)."""
        b, h, t = self.width_m, self.depth_m, self.wall_m
        web = h - t
        parts = [(b, t, h - t / 2, 0.0), (t, web, web / 2, b / 2 - t / 2)]
        parts.append((t, web, web / 2, -(b / 2 - t / 2)))
        area = sum(w * d for w, d, _, _ in parts)
        z_c = sum(w * d * z for w, d, z, _ in parts) / area
        i_h = sum(w * d**3 / 12 + w * d * (z - z_c) ** 2 for w, d, z, _ in parts)
        i_v = sum(d * w**3 / 12 + w * d * y**2 for w, d, _, y in parts)
        return i_h, i_v

    def torsion_constant_m4(self) -> float:
        """Open thin-walled section: sum of b t^3 / 3."""
        b, h, t = self.width_m, self.depth_m, self.wall_m
        return (b * t**3 + 2 * (h - t) * t**3) / 3


#: Chosen sections (the seed gives the arms' masses only): the lower arm's legs and its outer end
#: (where the legs have merged, twice a leg), the upper arm's legs, slimmer.
SECTIONS = {
    "lca_leg": Channel(0.016, 0.012, 0.0025),
    "lca_outer": Channel(0.030, 0.014, 0.003),
    "uca_leg": Channel(0.012, 0.009, 0.002),
}
#: Lengths from corner.xml's hardpoints (m): a lower leg from its pivot to the shock mount, the
#: outer segment from there to the ball joint, an upper leg from its pivot to the ball joint.
LCA_LEG_M = math.dist((0.032, -0.150, 0.052), (0.004, -0.066, 0.055))
LCA_OUTER_M = math.dist((0.004, -0.066, 0.055), (0.000, -0.030, 0.058))
UCA_LEG_M = math.dist((0.026, -0.128, 0.121), (-0.004, -0.040, 0.123))
#: The lumped legs' masses and their lever about the pivot line (corner.xml).
LEG_MASS_KG = {"lca_leg_bend": 0.020, "uca_leg_bend": 0.015}
LEG_LEVER_M = {"lca_leg_bend": 0.042, "uca_leg_bend": 0.043}


def section_joint_stiffness() -> dict[str, float]:
    """Each lumped arm joint's stiffness (N m/rad) from its beam: a bend or twist joint at the
    root of a segment of length L stands for that segment loaded at its tip (3 E I / L in
    bending, G J / L in twist); the upper arm's in-plane joint for its two legs as a truss
    (axial E A / L, at the legs' half-angle a: 2 sin^2 a E A / L at the ball joint, times the arm's
    length squared); a leg's lumped bending mass for the leg's first pinned-pinned bending mode."""
    lo, ll, ul = (SECTIONS[k] for k in ("lca_outer", "lca_leg", "uca_leg"))
    lo_h, lo_v = lo.second_moments_m4()
    half_angle = math.atan2(0.026, UCA_LEG_M)
    uca_x = 2 * math.sin(half_angle) ** 2 * E_PA * ul.area_m2() / UCA_LEG_M
    out = {
        "corner/lca_bend": 3 * E_PA * lo_h / LCA_OUTER_M,
        "corner/lca_bend_inplane": 3 * E_PA * lo_v / LCA_OUTER_M,
        "corner/lca_twist": G_PA * lo.torsion_constant_m4() / LCA_OUTER_M,
        "corner/uca_bend_inplane": uca_x * UCA_LEG_M**2,
    }
    for joint, section, length in (
        ("lca_leg_bend", ll, LCA_LEG_M),
        ("uca_leg_bend", ul, UCA_LEG_M),
    ):
        i_h, _ = section.second_moments_m4()
        mu = DENSITY_KG_PER_M3 * section.area_m2()
        f1 = (math.pi / length) ** 2 * math.sqrt(E_PA * i_h / mu) / (2 * math.pi)
        k_lin = LEG_MASS_KG[joint] * (2 * math.pi * f1) ** 2
        out[f"corner/{joint}"] = k_lin * LEG_LEVER_M[joint] ** 2
    return out

"""Can the control arms own the 10-20 Hz modes? The arms' joint stiffnesses from beam sections of a
glass-filled nylon arm, the rig's stand-ins (the single bearing's tilt, the bracket's rocking)
made as stiff as a pillow block and a bolted bulkhead are, and what stiffness each corner element
would need for a mode it owns in 10-20 Hz.

The seed traced its 10-20 Hz triplet to "flexing and rotating of the control arms" (§5.3.1);
`arm_stiffness.py` finds the calibrated twin's triplet owned by the plate's tilt, the stinger's
lateral stiffness (through the wheel's steer) and the bracket's rocking. Here:

1. **Sections.** Each arm's compliance from a section a 1/5-scale glass-filled nylon arm could
   have (`SECTIONS`: open channels, chosen, the seed gives no dimensions), E = 5.5 GPa (30 %
   glass-filled PA6, conditioned: datasheets give 5-7 GPa), G = E / 2 (1 + 0.38). Each lumped
   joint of corner.xml gets the stiffness of the beam it stands for (`section_joint_stiffness`).
2. **The twin with those arms**, and with the rig's stand-ins 10x and 100x stiffer than fitted
   (a pillow block's ball contacts and a bolted bulkhead are stiffer than the fitted 39 and
   33 N m/rad: a 1 N m moment would tilt them 1.5-2 degrees), in the stuck limit of the physical
   dissipation: its modes in 3-60 Hz, the corner's, the rig's and the tire's strain shares.
3. **What it would take**: each arm joint (and the hub's fore-aft pair, and all of them)
   softened from its section value until a mode in 10-20 Hz keeps >= 50 % of its strain energy
   in the corner with the arms holding at least half of that, and how far below the section
   value that is.

Linear, seconds. ``python experiments/investigations/arm_feasibility.py [--out DIR]``
"""

from __future__ import annotations

import sys
import time

import numpy as np

import rig
from rig.energy import mode_energies
from rig.model.arm_sections import E_PA, G_PA, SECTIONS, section_joint_stiffness
from rig.model.build import settled_data
from rig.sensitivity import stiffened
from rig.study.cli import finish_study, parse_study, run_study, study_parser
from rig.study.report import write_summary

RIG_STAND_INS = ("plate_pitch", "corner/bracket_pitch")
RIG_FACTORS = (1.0, 10.0, 100.0)
BAND_HZ = (10.0, 20.0)
CORNER_SHARE = 0.5


def twin():
    m = rig.build("assembled", stinger="short", friction=False, dissipation="physical")
    return m, settled_data(m)


def with_sections(m, d, sections: dict[str, float], rig_factor: float):
    for family, k in sections.items():
        j = m.joint(family).id
        m = stiffened(m, d, family, k / m.jnt_stiffness[j])
    for family in RIG_STAND_INS:
        m = stiffened(m, d, family, rig_factor)
    return m


def modes(m, d, lo=3.0, hi=60.0) -> list[dict]:
    return [q.row() for q in mode_energies(m, d, f_min_hz=lo, f_max_hz=hi, driven=True)]


#: Corner elements softened together: each arm joint alone, the hub's fore-aft compliance (both
#: arms in plane), and every arm joint at once.
SOFTENED = {
    **{k.removeprefix("corner/"): (k,) for k in section_joint_stiffness()},
    "both arms in plane": ("corner/lca_bend_inplane", "corner/uca_bend_inplane"),
    "every arm joint": tuple(section_joint_stiffness()),
}


def needed_softening(m, d, families: tuple[str, ...]) -> dict:
    """Soften ``families`` together by factors down to 1e-4 (27 steps) until a
    10-20 Hz mode keeps >= 50 % of its strain energy in the corner, the arms holding most of
    it; ``factor`` None if 1e-4 is not enough."""
    for factor in np.geomspace(1.0, 1e-4, 27):
        soft = m
        for family in families:
            soft = stiffened(soft, d, family, float(factor))
        for q in mode_energies(soft, d, f_min_hz=BAND_HZ[0], f_max_hz=BAND_HZ[1], driven=True):
            corner = q.strain_by_side()["corner"]
            if corner >= CORNER_SHARE and q.strain("arms") >= corner / 2:
                return {
                    "factor": float(factor),
                    "stiffness_n_m_per_rad": {
                        f: float(soft.jnt_stiffness[soft.joint(f).id]) for f in families
                    },
                    "frequency_hz": round(q.frequency_hz, 2),
                    "corner_share": round(corner, 3),
                    "arms_share": round(q.strain("arms"), 3),
                }
    return {"factor": None}


def evaluate() -> dict:
    m0, d = twin()
    sections = section_joint_stiffness()
    fitted = {k: float(m0.jnt_stiffness[m0.joint(k).id]) for k in sections}
    summary: dict = {
        "modulus_pa": E_PA,
        "shear_modulus_pa": G_PA,
        "sections_m": {k: vars(v) for k, v in SECTIONS.items()},
        "joint_stiffness_n_m_per_rad": {
            k: {"fitted": round(fitted[k], 3), "section": round(sections[k], 3)} for k in sections
        },
        "calibrated_twin": modes(m0, d),
        "section_arms": {},
        "needed_softening": {},
    }
    for factor in RIG_FACTORS:
        m = with_sections(m0, d, sections, factor)
        summary["section_arms"][f"rig_stand_ins_x{factor:g}"] = modes(m, d)
    stiff_rig = with_sections(m0, d, sections, RIG_FACTORS[-1])
    for name, families in SOFTENED.items():
        summary["needed_softening"][name] = needed_softening(stiff_rig, d, families)
    return summary


def report_rows(summary: dict) -> list[tuple]:
    rows = []
    for k, v in summary["joint_stiffness_n_m_per_rad"].items():
        rows.append(
            (f"{k} (N m/rad)", "-", f"section {v['section']:.4g}", f"fitted {v['fitted']:.4g}")
        )
    for key, ms in [("calibrated twin", summary["calibrated_twin"])] + [
        (f"section arms, {k}", v) for k, v in summary["section_arms"].items()
    ]:
        band = [q for q in ms if BAND_HZ[0] <= q["frequency_hz"] <= BAND_HZ[1]]
        rows.append(
            (
                f"{key}: modes in 10-20 Hz",
                "three, 13.5 / 14.7 / 16.5 Hz, the arms' (§5.3.1)",
                ", ".join(f"{q['frequency_hz']} Hz corner {100 * q['corner']:.0f} %" for q in band)
                or "none",
                "; ".join(f"{q['frequency_hz']} Hz: {q['largest']}" for q in ms),
            )
        )
    for name, n in summary["needed_softening"].items():
        rows.append(
            (
                f"{name}: softening from the section value for an arm-owned 10-20 Hz mode",
                "-",
                "not within 1e-4" if n["factor"] is None else f"x{n['factor']:.2g}",
                ""
                if n["factor"] is None
                else f"{n['frequency_hz']} Hz, corner {100 * n['corner_share']:.0f} %, arms "
                f"{100 * n['arms_share']:.0f} %; N m/rad "
                + ", ".join(f"{k}: {v:.3g}" for k, v in n["stiffness_n_m_per_rad"].items()),
            )
        )
    return rows


def main(argv=None) -> int:
    args = parse_study(study_parser(__doc__, "arm_feasibility", df_hz=None), argv)
    t0 = time.perf_counter()
    summary = evaluate()
    summary["wall_s"] = time.perf_counter() - t0
    write_summary(args.out, summary)
    return finish_study(
        args.out,
        "Can the control arms own the 10-20 Hz modes?",
        report_rows(summary),
        notes="Stuck limit of the physical dissipation, short stinger, one bearing; modes of what "
        "the rig measures (`rig.energy.mode_energies`, driven). Sections chosen "
        "(`SECTIONS`), modulus of 30 % glass-filled PA6. "
        "Regenerate: `python experiments/investigations/arm_feasibility.py`.",
        wall_s=summary["wall_s"],
    )


if __name__ == "__main__":
    sys.exit(run_study(main))

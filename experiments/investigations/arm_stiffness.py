"""Which element owns which 10-20 Hz mode: each mode's frequency change when each element's
stiffness is raised 20 % (`rig.sensitivity`, the rest state held), with the share of its strain
energy in the corner's own compliance, the rig's and the tire's (`rig.energy.SIDES`).

The seed traced its 10-20 Hz peaks to "rotation of the tire and control arms" (§5.3.1): a mode
the arms own moves when the arms are made stiffer, and not when the stinger or the bearing
plate is. For the assembled car with the short stinger (one and two bearings) and with the
long stinger, in each dissipation model's stuck limit (seconds).

    python experiments/investigations/arm_stiffness.py [--out DIR]
"""

from __future__ import annotations

import sys
import time

import rig
from rig.energy import mode_energies
from rig.model.build import settled_data
from rig.sensitivity import stiffness_sensitivities
from rig.study.cli import finish_study, parse_study, run_study, study_parser
from rig.study.report import write_summary

BAND_HZ = (10.0, 20.0)
FACTOR = 1.2
#: name -> options of the assembled car.
CASES = {
    "short_stinger": dict(stinger="short"),
    "two_bearings": dict(stinger="short", bearings=2),
    "long_stinger": dict(stinger="long"),
}
MODELS = ("stand_in", "physical")
TOP = 5


def evaluate_case(options: dict) -> list[dict]:
    m = rig.build("assembled", friction=False, **options)
    d = settled_data(m)
    energies = mode_energies(m, d, f_min_hz=BAND_HZ[0], f_max_hz=BAND_HZ[1], driven=True)
    shifts = stiffness_sensitivities(m, d, f_min_hz=BAND_HZ[0], f_max_hz=BAND_HZ[1], factor=FACTOR)
    out = []
    for q, s in zip(energies, shifts, strict=True):
        out.append(
            {
                "frequency_hz": round(s.frequency_hz, 3),
                "damping_ratio": round(q.damping_ratio, 4),
                "owner": s.owner(),
                "shift_percent": {
                    k: round(100 * v, 2) for k, v in list(s.shift_by_family.items())[:TOP]
                },
                "first_order_percent": {
                    k: round(100 * v, 2)
                    for k, v in sorted(s.estimate_by_family.items(), key=lambda kv: -abs(kv[1]))[
                        :TOP
                    ]
                },
                "strain_by_side": {k: round(v, 3) for k, v in q.strain_by_side().items()},
                "arms_strain_share": round(q.strain("arms"), 4),
            }
        )
    return out


def report_rows(summary: dict) -> list[tuple]:
    rows = []
    for key, modes in summary.items():
        if "/" not in key:  # the factor, the band, the wall time
            continue
        for q in modes:
            sides = q["strain_by_side"]
            rows.append(
                (
                    f"{key}: {q['frequency_hz']:.2f} Hz",
                    "rotation of the tire and control arms",
                    f"owner {q['owner']} ({q['shift_percent'][q['owner']]:+.2f} %)",
                    f"corner {100 * sides['corner']:.0f} % / rig {100 * sides['rig']:.0f} % / "
                    f"tire {100 * sides['tire']:.0f} % (arms {100 * q['arms_strain_share']:.1f} %); "
                    f"shifts % {q['shift_percent']}",
                )
            )
    return rows


def main(argv=None) -> int:
    args = parse_study(study_parser(__doc__, "arm_stiffness", df_hz=None), argv)
    t0 = time.perf_counter()
    summary: dict = {"factor": FACTOR, "band_hz": list(BAND_HZ)}
    for dissipation in MODELS:
        for name, options in CASES.items():
            key = f"{dissipation}/{name}"
            print(f"{key} ...", flush=True)
            summary[key] = evaluate_case(dict(options, dissipation=dissipation))
    summary["wall_s"] = time.perf_counter() - t0
    write_summary(args.out, summary)
    return finish_study(
        args.out,
        "Which element owns which 10-20 Hz mode: each element 20 % stiffer",
        report_rows(summary),
        notes="Modes of what the rig measures (the structure beyond the load cell), stuck limit; "
        "each spring family raised 20 % with its rest force held (`rig.sensitivity`); "
        "'first order' is half the element's strain energy share times the stiffening. "
        "Regenerate: `python experiments/investigations/arm_stiffness.py`.",
        wall_s=summary["wall_s"],
    )


if __name__ == "__main__":
    sys.exit(run_study(main))

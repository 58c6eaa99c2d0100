"""The seed's numbers: every value of the dissertation (``../shared/seed/``, chapters 3-5) that the
models take as input or the studies, tests and reports compare against, in one place, by the
section of ``../shared/REFERENCE.md`` that lists it (with its figure, table or equation).

The analytic quarter cars' parameters (Table 2, Table 4) are `fbs.analytic.FULL_SCALE` and
`fbs.analytic.SMALL_SCALE` (`fbs` reads nothing of `rig`); they are named here too, so a reader
finds every seed value from this module.
"""

from __future__ import annotations

from fbs.analytic import FULL_SCALE, SMALL_SCALE

__all__ = [
    "FULL_SCALE",
    "SMALL_SCALE",
    "car_top_if_suspension_adds_alike_hz",
    "STOCK_WIRE_CAR_TOP_IMPLIED_HZ",
    "TWO_DOF_PEAKS_HZ",
    "TIRE_SUBSYSTEM_PEAK_HZ",
    "NEW_TIRE_PEAK_HZ",
    "NEW_TIRE_CAR_SECOND_PEAK_HZ",
    "BELT_MASS_KG",
    "THREE_DOF_PEAKS_HZ",
    "THREE_DOF_TIRE_PEAKS_HZ",
    "THREE_DOF_NEW_TIRE_PEAKS_HZ",
    "EQ141_N_MM",
    "STATIC_TIRE_LOAD_N",
    "NONLINEAR_DEFLECTION_MM",
    "LINEAR_SMALL_SCALE_PEAKS_HZ",
    "STOCK_SPRING_N_PER_M",
    "STIFF_SPRING_N_PER_M",
    "SPRING_RANGE_N_PER_M",
    "BEARING_MU",
    "FIRST_VERTICAL_HZ",
    "ARM_PEAKS_HZ",
    "DOMINANT_PEAK_HZ",
    "SUSPENSION_ALONE_PEAKS_HZ",
    "TIRE_ALONE_HZ",
    "DECOUPLED_TIRE_HZ",
    "SOFT_CAR",
    "FRAME_MODES_ABOVE_HZ",
    "RIGID_RING",
    "TABLE3",
    "LOADED_TIRE_HZ",
    "RESIDUAL_STIFFNESS_SHIFT_PCT",
    "AS_BUILT_SWAY_HZ",
    "REDESIGN_FIRST_MODE_ABOVE_HZ",
]

# --- §1 Analytical models (§3.1, §5.1, Table 2) ------------------------------------------------
#: The full-scale 2-DOF quarter car's receptance peaks (Figs 32-36).
TWO_DOF_PEAKS_HZ = (1.16, 11.1)
#: The tire subsystem's peak, and the "new" lighter, stiffer tire's (§5.1).
TIRE_SUBSYSTEM_PEAK_HZ = 15.5
NEW_TIRE_PEAK_HZ = 16.8
#: The car's second peak with the new tire recoupled.
NEW_TIRE_CAR_SECOND_PEAK_HZ = 11.7
#: The 3-DOF model's belt mass (kg) and its peaks: the car, the tire subsystem, the new tire (§5.1.1).
BELT_MASS_KG = 7.25
THREE_DOF_PEAKS_HZ = (1.17, 10.9, 68.33)
THREE_DOF_TIRE_PEAKS_HZ = (14.09, 71.17)
THREE_DOF_NEW_TIRE_PEAKS_HZ = (15.16, 76.51)

# --- §2 Small-scale simulation (§4.2.1.1, §5.2.2, Table 4) -------------------------------------
#: Eq 141, the foam tire's static curve: F (N) = polyval(EQ141_N_MM, d (mm)), fitted on 0-62 N.
EQ141_N_MM = (-0.0697, 1.2336, 3.7936, 0.0)
#: The static load per tire (N; 5 lbf).
STATIC_TIRE_LOAD_N = 22.2
#: The nonlinear run's tire deflection range (mm).
NONLINEAR_DEFLECTION_MM = (2.17, 3.50)
#: The linear small-scale model's peaks (Hz), as the seed prints them (with Table 4's 1119 N/m).
LINEAR_SMALL_SCALE_PEAKS_HZ = (4.5, 17.25)
#: The coil springs (N/m): the stock one (§4.2.1.1), the stiffest (Figs 99-102) and the range sold.
STOCK_SPRING_N_PER_M = 1199.0
STIFF_SPRING_N_PER_M = 1538.0
SPRING_RANGE_N_PER_M = (824.0, 1538.0)

# --- §3 The physical rig (§4.3, §4.4) -----------------------------------------------------------
#: Measured static friction coefficient of the bearing plate, by number of bearings.
BEARING_MU = {1: 0.013, 2: 0.057}
#: The bare rig's frame modes lie at or above this (Hz): flat over 0-60 Hz (Fig 74).
FRAME_MODES_ABOVE_HZ = 230.0

# --- §4 What the real rig measured (§5.3) --------------------------------------------------------
#: The heavily damped first vertical mode of the assembled car (Figs 76-78).
FIRST_VERTICAL_HZ = 9.0
#: The three assembled-car peaks in 10-20 Hz (Figs 81-84).
ARM_PEAKS_HZ = (13.5, 14.7, 16.5)
#: The assembled car's dominant peak, "near 45 Hz" (Figs 75-78).
DOMINANT_PEAK_HZ = 45.0
#: The suspension alone on the stinger (Figs 96-98): the lower arm flexing, then two more peaks.
SUSPENSION_ALONE_PEAKS_HZ = (45.0, 52.0, 57.0)
#: The tires alone, wire-preloaded (Figs 94, 110).
TIRE_ALONE_HZ = {"stock": 47.3, "soft": 39.8}
#: The dominant peak experiments/calibration/calibrate.py fits the stinger car's top to: the
#: seed's "near 45 Hz" read off Figs 76 and 84, just below the stock tire alone's 47.3 Hz.
DOMINANT_PEAK_FIT_HZ = 46.5
#: What experiments/calibration/calibrate.py fits the twin to, by name: each target's seed
#: value(s) and the summary keys of the studies' rows that report it. Those rows are marked
#: "fitted" in the reports; every other row that compares with the seed is a prediction.
CALIBRATION_TARGETS = {
    "first vertical mode, one bearing (Hz)": (FIRST_VERTICAL_HZ, ("first_vertical_peak_hz",)),
    "the car's 10-20 Hz peaks, short stinger (Hz)": (
        ARM_PEAKS_HZ,
        ("arm_peaks_hz", "assembled_peaks_10_20_hz", "assembled_peaks_hz"),
    ),
    "the car's dominant peak, short stinger (Hz)": (DOMINANT_PEAK_FIT_HZ, ()),
    "suspension alone on the stinger (Hz)": (
        SUSPENSION_ALONE_PEAKS_HZ,
        ("suspension_alone_peaks_hz",),
    ),
    "tires alone, wire-preloaded (Hz)": (
        TIRE_ALONE_HZ,
        ("tire_alone_peak_hz", "soft_tire_alone_peak_hz", "tire_alone_peak_hz_full_interface"),
    ),
}
#: The summary keys of rows the calibration fitted (`CALIBRATION_TARGETS`).
FITTED_SUMMARY_KEYS = frozenset(k for _, keys in CALIBRATION_TARGETS.values() for k in keys)
#: The decoupled tire, suspension known, stinger support, hub z (Figs 104-105).
DECOUPLED_TIRE_HZ = 49.3
#: The tire known (Figs 111-114): the recoupled and the measured car on the soft tire, the worst
#: peak offset (%), the top peak's offset (%, recoupled below measured) and its level (dB).
SOFT_CAR = {
    "peaks_recoupled_hz": (13.5, 14.4, 16.7, 47.7),
    "peaks_measured_hz": (13.5, 14.4, 15.6, 48.3),
    "worst_offset_pct": 6.6,
    "top_offset_pct": -1.3,
    "top_db": 16.43,
}


def car_top_if_suspension_adds_alike_hz(
    tire_alone_hz: float,
    other_tire_alone_hz: float,
    other_car_top_hz: float,
    mass_ratio: float = 1.0,
) -> float:
    """The car's top on a tire whose top alone is ``tire_alone_hz``, read off another tire's car
    and alone as one hub mode each: a tire's stiffness on the mass its tire-alone test shakes,
    and in the car that stiffness and the suspension's on the car's hub mass, the same
    suspension under both tires. ``mass_ratio``: the tire-alone test's mass over the car's hub
    mass (the seed gives neither; at most 1, the tire alone carries the wheel without the upright
    and the arms). The car's top squared is then the other car's plus ``mass_ratio`` times the
    difference of the tires alone's squares. A reading, not a measurement: it holds if the top is
    a single hub mode, which the seed doubts for the stinger car (§5.3.1: "a combination of tire
    and control arm dynamics")."""
    if not 0.0 < mass_ratio <= 1.0:
        raise ValueError(
            f"mass_ratio is a tire-alone mass over the car's hub mass, in (0, 1]: {mass_ratio}"
        )
    return (other_car_top_hz**2 + mass_ratio * (tire_alone_hz**2 - other_tire_alone_hz**2)) ** 0.5


#: The stock-tire wire car's top that the soft-tire car (Figs 109-114) implies on the one-hub-mode
#: reading, at equal masses (`car_top_if_suspension_adds_alike_hz`): the upper end of what the
#: reading allows; any lighter tire-alone mass puts it between the soft car's top and this.
STOCK_WIRE_CAR_TOP_IMPLIED_HZ = car_top_if_suspension_adds_alike_hz(
    TIRE_ALONE_HZ["stock"], TIRE_ALONE_HZ["soft"], SOFT_CAR["peaks_measured_hz"][-1]
)

# --- §6 Rigid-ring full-scale simulation (§5.2, Figs 44-64, Table 3) ----------------------------
#: The rigid-ring car's findings: the car's peaks and its belt mode (Fig 46), the tire alone
#: (Fig 47), the loaded tire by decoupling the analytic suspension (Fig 52), the residual
#: stiffness's swing over time and the car's mean over the tire alone's (Figs 49-50), and the band
#: below which the recoupled cars may stray (Figs 53-64).
RIGID_RING = {
    "assembled_peaks_hz": (1.16, 11.1),
    "belt_peak_hz": 68.0,
    "belt_level_below_main_db": 40.0,
    "tire_alone_peak_hz": 13.7,
    "loaded_tire_peak_hz": 14.4,
    "loaded_tire_damping_ratio": 0.01,
    "residual_swing_car_pct": 1.8,
    "residual_swing_tire_alone_pct": 0.25,
    "residual_stiffness_shift_pct": 6.2,
    "residual_car_mean_n_per_m": 2.2e5,
    "recoupled_peak_error_band_hz": 2.0,
}
#: Table 3: the car's mean residual stiffness (N/m), its change from the original (N/m) and that
#: change as printed (%), by suspension variant.
TABLE3 = {
    "original": (2.200e5, None, None),
    "+10% sprung": (2.212e5, 1.15e3, 0.5),
    "-10% sprung": (2.189e5, -1.16e3, -0.5),
    "+10% unsprung": (2.202e5, 1.34e2, 0.06),
    "-10% unsprung": (2.199e5, -1.35e2, -0.06),
}
LOADED_TIRE_HZ = RIGID_RING["loaded_tire_peak_hz"]
RESIDUAL_STIFFNESS_SHIFT_PCT = RIGID_RING["residual_stiffness_shift_pct"]

# --- §7 The CenTiRe rig (§4.1) ---------------------------------------------------------------------
#: The as-built support-beam sway band (Hz), and the frequency the redesign's first mode lies
#: "just above".
AS_BUILT_SWAY_HZ = (10.0, 15.0)
REDESIGN_FIRST_MODE_ABOVE_HZ = 70.0

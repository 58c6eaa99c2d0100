"""The seed's measured values that several studies and tests compare against (seed chapter 5;
../shared/REFERENCE.md §4 lists them with their figures)."""

from __future__ import annotations

#: The three assembled-car peaks in 10-20 Hz (Figs 81-84).
ARM_PEAKS_HZ = (13.5, 14.7, 16.5)
#: The heavily damped first vertical mode of the assembled car (Figs 76-78).
FIRST_VERTICAL_HZ = 9.0
#: The suspension alone on the stinger (Figs 96-98): the lower arm flexing, then two more peaks.
SUSPENSION_ALONE_PEAKS_HZ = (45.0, 52.0, 57.0)
#: The tires alone, wire-preloaded (Figs 94, 110).
TIRE_ALONE_HZ = {"stock": 47.3, "soft": 39.8}
#: The decoupled tire, suspension known, stinger support, hub z (Figs 104-105).
DECOUPLED_TIRE_HZ = 49.3
#: The stiff spring of Figs 99-102 (N/m).
STIFF_SPRING_N_PER_M = 1538.0
#: The full-scale rigid-ring quarter car (§5.2): the loaded tire by decoupling the analytic
#: suspension (Fig 52), and how much stiffer the car's residual stiffness is than the tire
#: alone's on average (Fig 49).
LOADED_TIRE_HZ = 14.4
RESIDUAL_STIFFNESS_SHIFT_PCT = 6.2
#: The CenTiRe rig (§4.1): the as-built support-beam sway band, and the frequency the redesign's
#: first mode lies "just above".
AS_BUILT_SWAY_HZ = (10.0, 15.0)
REDESIGN_FIRST_MODE_ABOVE_HZ = 70.0

"""The force controller of a stepped sine: the next coil drive of a line, from the drives it has
tried and the load-cell forces they gave.

A linear line needs one proportional correction (``drive * level / force``). A frictional line
may not: where the plate or the shock's seal breaks away, the force per drive jumps (the
sliding suspension alone bouncing on its coil), so the proportional step overshoots by far,
out of the stroke.
So, as a shaker controller limits its drive's rate, a correction changes the drive by at most
`MAX_DRIVE_STEP`; once two drives bracket the level, the next is found between them (the
log-log secant); and the drive is raised only as far as the travel the line measured says the
armature and the wire have room for.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

__all__ = ["MAX_DRIVE_STEP", "next_drive"]

#: The largest factor one correction raises (or lowers) a line's drive by (6 dB).
MAX_DRIVE_STEP = 2.0


def next_drive(
    tried: Sequence[tuple[float, float]],
    level_n: float,
    *,
    cap_n: float = math.inf,
    room_scale: float = math.inf,
) -> float:
    """The next coil drive (N) of a line after ``tried``, its ``(drive_n, load_cell_n)`` so far
    (the last is the current), to bring the load cell to ``level_n``.

    The proportional correction, unless it leaves the bracket of the drives tried below and above
    the level (then the log-log secant between the bracket's ends); within `MAX_DRIVE_STEP` of
    the current drive; at most ``cap_n`` (the hardware's, held); raised at most to
    ``room_scale`` times the current drive (how far its measured travel may grow: the drive is
    never lowered for it)."""
    drive, force = tried[-1]
    if not (drive > 0 and force > 0 and level_n > 0):
        raise ValueError(
            f"drives, forces and the level must be positive; got {tried[-1]}, {level_n}"
        )
    proposal = drive * level_n / force
    below = [(g, f) for g, f in tried if f < level_n]
    above = [(g, f) for g, f in tried if f > level_n]
    if below and above:
        lo, hi = max(below), min(above)
        if lo[0] < hi[0] and not lo[0] < proposal < hi[0]:
            t = math.log(level_n / lo[1]) / math.log(hi[1] / lo[1])
            proposal = math.exp(math.log(lo[0]) + t * math.log(hi[0] / lo[0]))
    proposal = min(max(proposal, drive / MAX_DRIVE_STEP), drive * MAX_DRIVE_STEP)
    if proposal > drive:
        proposal = min(proposal, max(drive, drive * room_scale))
    return min(proposal, cap_n)

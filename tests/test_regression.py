"""CI regression on the decoupled tire peak (issue 5), through the experiments' own code paths.

Coarse frequency axes, no stored answers: each test recomputes the decoupling and compares it
with the tire alone and with the seed's 47.3 Hz.
"""

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "experiments"))

from suspension_known import decoupled_tire_peak, seed_faithful_decoupling  # noqa: E402

AXIS_HZ = np.arange(25.0, 70.0, 0.05)


def test_decoupled_tire_peak():
    """Best practice: suspension linearised at the assembled pose under the tire's static load,
    the five-DOF hub interface the wheel bearing transmits."""
    decoupled, alone = decoupled_tire_peak(AXIS_HZ)
    assert abs(decoupled / alone - 1) < 0.02
    assert abs(decoupled / 47.3 - 1) < 0.05


@pytest.mark.xfail(strict=True, reason="not yet: the twin's vertical-only decoupling peaks at 51.6 Hz against the tire "
                   "alone's 47.3 Hz (+9.1 %; seed +4.1 %), `python experiments/suspension_known.py`")
def test_seed_faithful_decoupling_stays_near_the_tire_alone():
    """Stinger-supported suspension, hub z only, as the seed did (it got 49.3 Hz against 47.3 Hz:
    +4.1 %). The seed's 10-20 Hz residue is not reproduced yet (the twin has no visible 10-20 Hz
    arm peaks), so only the peak is guarded here."""
    decoupled, alone, _ = seed_faithful_decoupling(np.arange(2.0, 70.0, 0.05))
    assert abs(decoupled / alone - 1) < 0.06


def test_recoupled_soft_tire_top_peak():
    """The flagship (`experiments/tire_known.py`, hub z interface as the seed): decouple the
    stock tire, recouple the soft one; the top peak lands within 3 % of the simulated car's."""
    from tire_known import peaks, study, zz

    f = np.arange(2.0, 70.0, 0.1)
    v = study(f)["vertical"]
    top = lambda frf: max(peaks(f, zz(frf), 25.0, 70.0), key=lambda p: p.magnitude_db).frequency_hz
    assert abs(top(v["recoupled_soft"]) / top(v["assembled_soft"]) - 1) < 0.03

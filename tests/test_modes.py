"""`rig modes`: LSCF poles from the stability diagram and LSFD shapes of an FRF file."""

from __future__ import annotations

import json

import numpy as np
import pytest

import fbs
from rig.cli import main
from rig.identification import identify_modes, mac
from rig.io.store import StoredFRF, write_frfs


def _three_dof():
    """Three masses in a chain with modal damping: (FRF accelerance per force at a, natural
    frequencies Hz, damping ratios, mass-normalised shapes)."""
    m = np.diag([1.0, 1.5, 0.8])
    k = np.array([[3e4, -1e4, 0], [-1e4, 2e4, -1e4], [0, -1e4, 1.5e4]])
    w2, V = np.linalg.eig(np.linalg.solve(m, k))
    order = np.argsort(w2)
    w2, V = w2[order], V[:, order]
    V = V / np.sqrt(np.einsum("ij,ij->j", V, m @ V))
    zeta = np.array([0.01, 0.02, 0.015])
    c = m @ V @ np.diag(2 * zeta * np.sqrt(w2)) @ V.T @ m
    f = np.arange(1.0, 40.0, 0.05)
    H = np.array([np.linalg.inv(k - w**2 * m + 1j * w * c) for w in 2 * np.pi * f])[:, :, :1]
    frf = fbs.FRF(f, H, ["a:z", "b:z", "c:z"], ["a:z"]).to("accelerance")
    return frf, np.sqrt(w2) / (2 * np.pi), zeta, V


def test_rig_modes_recovers_a_known_three_dof_system(tmp_path, capsys):
    frf, f_n, zeta, V = _three_dof()
    path = tmp_path / "three.h5"
    write_frfs(path, {"chain": StoredFRF(frf)})
    out = tmp_path / "modes.json"
    assert main(["modes", str(path), "--f-min", "5", "--f-max", "35", "--json", str(out)]) == 0
    assert (tmp_path / "three_modes.png").stat().st_size > 0
    modes = json.loads(out.read_text())["modes"]
    assert len(modes) == 3
    for q, f_true, z_true, shape in zip(modes, f_n, zeta, V.T, strict=True):
        assert q["frequency_hz"] == pytest.approx(f_true, rel=0.005)
        assert q["damping_ratio"] == pytest.approx(z_true, rel=0.05)
        found = np.array([complex(*q["shape"][o]) for o in ("a:z", "b:z", "c:z")])
        assert mac(found, shape) > 0.99
    assert "no stable mode" not in capsys.readouterr().out


def test_a_band_without_modes_says_so_and_a_bad_band_is_refused(tmp_path, capsys):
    frf, *_ = _three_dof()
    fit = identify_modes(frf, 14.0, 20.0)  # between the first two modes
    assert fit.modes == []
    with pytest.raises(fbs.FrequencyAxisError, match="no line in 50-60 Hz"):
        identify_modes(frf, 50.0, 60.0)
    path = tmp_path / "three.h5"
    write_frfs(path, {"chain": StoredFRF(frf)})
    assert main(["modes", str(path), "--f-min", "50", "--f-max", "60", "--no-png"]) == 2
    assert "no line in 50-60 Hz" in capsys.readouterr().err


@pytest.mark.slow
def test_rig_modes_finds_the_cars_10_20_hz_modes_in_a_measured_file(tmp_path):
    """A stepped sine of the car (short stinger) recording the arm accelerometers too: the three
    10-20 Hz modes, each within 1 % of the twin's mode nearest it, with the twin's shape at the
    file's 15 responses (MAC >= 0.9)."""
    car = tmp_path / "car.h5"
    argv = "run assembled --option stinger=short --responses arms --excitation stepped-sine"
    argv += " --f-min 5 --f-max 40"
    assert main(argv.split() + ["--df", "0.1", "--level", "1", "--out", str(car)]) == 0
    out = tmp_path / "modes.json"
    assert main(["modes", str(car), "--f-min", "10", "--f-max", "20", "--json", str(out)]) == 0
    modes = json.loads(out.read_text())["modes"]
    assert len(modes) == 3
    assert len(json.loads(out.read_text())["outputs"]) == 15
    for q in modes:
        assert q["frequency_hz"] == pytest.approx(q["twin_frequency_hz"], rel=0.01)
        assert q["damping_ratio"] == pytest.approx(q["twin_damping_ratio"], rel=0.1)
        assert q["mac"] >= 0.9

"""UFF both ways: the export's units, abscissa, coherence and geometry as pyuff reads them, and
`fbs.read_uff` / `rig import` reading ours, pyuff's and SDynPy's UFF58 records back."""

from __future__ import annotations

import numpy as np
import pytest
import pyuff

import fbs
from rig.cli import main
from rig.io.store import StoredFRF, read_frfs, write_frfs
from rig.io.uff import UFF_NODES, point_positions_m


def _car(f) -> fbs.FRF:
    rng = np.random.default_rng(3)
    H = rng.standard_normal((f.size, 3, 1)) + 1j * rng.standard_normal((f.size, 3, 1))
    return fbs.FRF(f, H, ["hub:z", "unsprung:z", "sprung:z"], ["hub:z"], "accelerance")


def _export(tmp_path, groups) -> object:
    h5, uff = tmp_path / "a.h5", tmp_path / "a.uff"
    write_frfs(h5, groups)
    assert main(["export", str(h5), "--uff", str(uff)]) == 0
    return uff


def test_the_export_carries_si_units_even_abscissa_coherence_and_geometry(tmp_path):
    f = np.arange(5.0, 40.01, 0.5)
    car = _car(f)
    coherence = np.linspace(0.5, 1.0, f.size)[:, None, None] * np.ones((1, 3, 1))
    uneven = fbs.FRF(
        np.geomspace(5, 40, 9), np.ones((9, 1, 1)) * 2j, ["hub:z"], ["hub:z"], "receptance"
    )
    uff = _export(
        tmp_path,
        {
            "assembled": StoredFRF(car, coherence, estimator="stepped sine"),
            "assembled_H2": StoredFRF(car.replace(H=car.H * 1.01), estimator="H2"),
            "tire": StoredFRF(uneven),
        },
    )
    sets = pyuff.UFF(str(uff)).read_sets()
    assert [d["type"] for d in sets[:4]] == [164, 15, 2411, 82]
    assert sets[0]["units_code"] == 1
    nodes = dict(
        zip(
            sets[1]["node_nums"],
            zip(sets[1]["x"], sets[1]["y"], sets[1]["z"], strict=True),
            strict=True,
        )
    )
    where = point_positions_m(["hub", "unsprung", "sprung"])
    for point, xyz in where.items():
        np.testing.assert_allclose(nodes[UFF_NODES[point]], xyz, atol=1e-5)
    np.testing.assert_allclose(sets[2]["x"], sets[1]["x"], atol=1e-5)  # 2411: the same nodes
    lines = [n for n in sets[3]["nodes"] if n]
    assert set(lines) <= set(nodes) and len(lines) >= 2
    frfs = [d for d in sets if d["type"] == 58 and d["func_type"] == 4]
    cohs = [d for d in sets if d["type"] == 58 and d["func_type"] == 6]
    assert len(frfs) == 3 + 3 + 1 and len(cohs) == 3
    first = frfs[0]
    assert first["abscissa_spacing"] == 1 and first["abscissa_inc"] == pytest.approx(0.5)
    assert (first["ordinate_axis_units_lab"], first["ordinate_len_unit_exp"]) == ("m/s^2", 1)
    assert (first["orddenom_axis_units_lab"], first["orddenom_force_unit_exp"]) == ("N", 1)
    assert (first["ordinate_spec_data_type"], first["orddenom_spec_data_type"]) == (12, 13)
    h2 = [d for d in frfs if d["id3"].strip() == "assembled_H2"]
    assert h2 and all(d["id1"].startswith("H2 ") and d["id5"].startswith("H2") for d in h2)
    tire = [d for d in frfs if d["id3"].strip() == "tire"][0]
    assert tire["abscissa_spacing"] == 0 and tire["ordinate_axis_units_lab"] == "m"
    np.testing.assert_array_equal(cohs[1]["data"], coherence[:, 1, 0])


def test_read_uff_returns_the_exported_frfs_exactly_and_rig_import_keeps_the_coherence(tmp_path):
    f = np.arange(5.0, 40.01, 0.5)
    car = _car(f)
    coherence = np.linspace(0.5, 1.0, f.size)[:, None, None] * np.ones((1, 3, 1))
    uneven = fbs.FRF(
        np.geomspace(5, 40, 9), np.arange(9.0)[:, None, None] * 1j, ["hub:z"], ["hub:z"]
    )
    uff = _export(tmp_path, {"assembled": StoredFRF(car, coherence), "tire": StoredFRF(uneven)})
    back = fbs.read_uff(uff)
    assert set(back) == {"assembled", "tire"}
    for name, frf in (("assembled", car), ("tire", uneven)):
        got = back[name]
        assert (got.outputs, got.inputs, got.quantity) == (frf.outputs, frf.inputs, frf.quantity)
        np.testing.assert_allclose(got.H, frf.H, rtol=1e-12, atol=0)
        np.testing.assert_allclose(got.frequency_hz, frf.frequency_hz, rtol=1e-12)
    out = tmp_path / "imported.h5"
    assert main(["import", str(uff), "--out", str(out)]) == 0
    imported = read_frfs(out)
    np.testing.assert_array_equal(imported["assembled"].coherence, coherence)
    assert imported["tire"].coherence is None
    assert imported["assembled"].provenance["parameters"]["command"] == "import"


def test_read_uff_labels_another_tools_records_by_node_and_turns_negative_directions(tmp_path):
    """A record written by pyuff with no labels of ours: node 7 along -z per force at node 1
    along +z reads as 7:z (or the named point) with its sign turned; a matrix with a missing
    entry is refused naming it."""
    f = np.linspace(10.0, 50.0, 5)
    data = np.arange(5.0) + 2j
    path = tmp_path / "other.uff"
    uff = pyuff.UFF(str(path))

    def record(rsp_node, rsp_dir, ref_node):
        """A mobility record of the 5 lines, per force at ``ref_node`` along +z."""
        uff.write_sets(
            pyuff.prepare_58(
                binary=0, id1="r", id2="", id3="bench", id4="", id5="", func_type=4,
                rsp_node=rsp_node, rsp_dir=rsp_dir, ref_node=ref_node, ref_dir=3,
                ord_data_type=6, num_pts=5, abscissa_spacing=1, abscissa_min=10.0,
                abscissa_inc=10.0, abscissa_spec_data_type=18, ordinate_spec_data_type=11,
                orddenom_spec_data_type=13, data=data, x=f,
            ),
            mode="add",
        )  # fmt: skip

    record(7, -3, 1)
    record(1, 3, 1)
    frf = fbs.read_uff(path)["bench"]
    assert frf.outputs == ("7:z", "1:z") and frf.inputs == ("1:z",) and frf.quantity == "mobility"
    np.testing.assert_allclose(frf.response("7:z", "1:z"), -data)
    named = fbs.read_uff(path, nodes={7: "knuckle", 1: "hub"})["bench"]
    assert named.outputs == ("knuckle:z", "hub:z")
    record(7, 3, 7)  # a column of its own: 1:z / 7:z now missing
    with pytest.raises(fbs.ShapeError, match="no record of 1:z / 7:z"):
        fbs.read_uff(path)
    (tmp_path / "junk.uff").write_text("not a universal file\n")
    with pytest.raises(fbs.FBSError, match="junk.uff"):
        fbs.read_uff(tmp_path / "junk.uff")


@pytest.mark.slow
def test_read_uff_reads_sdynpys_uff58(tmp_path):
    """SDynPy (installed by `make test`) writes a dataset 58 record with its own writer; read
    back by `fbs.read_uff` to the same numbers, node and direction. In its own process: SDynPy
    starts Qt, which needs an offscreen platform without a display."""
    import os
    import subprocess
    import sys

    path = tmp_path / "sdynpy.uff"
    script = (
        "import sys, numpy as np\n"
        "from sdynpy.fileio.sdynpy_uff_datasets.sdynpy_uff_dataset_58 import "
        "Sdynpy_UFF_Dataset_58 as D\n"
        "f = np.linspace(5.0, 45.0, 9); h = (1 + np.arange(9.0)) * (0.5 - 1j)\n"
        "d = D('FRF', '', 'sdynpy bench', '', '', 4, 0, 0, 0, 'NONE', 3, 3, 'NONE', 1, 3,\n"
        "      18, 0, 0, 0, 'frequency', 'Hz', 12, 1, 0, 0, 'acceleration', 'm/s^2',\n"
        "      13, 0, 1, 0, 'force', 'N', 0, 0, 0, 0, 'NONE', 'NONE', 0.0, f, h)\n"
        "s = d.write_string() if callable(d.write_string) else d.write_string\n"
        "open(sys.argv[1], 'w').write('    -1\\n    58\\n' + s + '    -1\\n')\n"
    )
    env = dict(os.environ, QT_QPA_PLATFORM="offscreen", XDG_RUNTIME_DIR=str(tmp_path))
    done = subprocess.run(
        [sys.executable, "-c", script, str(path)],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr[-1500:]
    frf = fbs.read_uff(path, nodes={3: "sprung", 1: "hub"})["sdynpy bench"]
    assert frf.outputs == ("sprung:z",) and frf.inputs == ("hub:z",)
    assert frf.quantity == "accelerance"
    np.testing.assert_allclose(frf.frequency_hz, np.linspace(5.0, 45.0, 9), rtol=1e-9)
    np.testing.assert_allclose(frf.H[:, 0, 0], (1 + np.arange(9.0)) * (0.5 - 1j), rtol=1e-9)

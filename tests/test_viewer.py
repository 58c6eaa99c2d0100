"""rerun recordings: the rig in 3D, time series and FRFs, read back with rerun's reader."""

import numpy as np

import rig
from rig.io.viewer import entity_paths, log_frf, log_model, log_series, open_recording


def test_recording_holds_model_series_and_frfs(tmp_path, built):
    m = built("tire_only", excitation="virtual")
    d = rig.settled_data(m)
    f = np.arange(30.0, 60.0, 0.5)
    frf = rig.linear_frf(
        m, inputs=["hub:z"], outputs=["hub:z"], frequency_hz=f, quantity="accelerance"
    )
    path = tmp_path / "t.rrd"
    rec = open_recording(path)
    frames = np.stack([d.qpos, d.qpos])
    log_model(rec, m, frames, np.array([0.0, 0.1]))
    log_series(rec, "signals/force_n", np.arange(5) * 0.01, np.sin(np.arange(5)))
    log_frf(rec, "tire_only", frf)
    rec.flush()
    del rec
    paths = entity_paths(path)
    assert "/frf/tire_only/hub_z/hub_z/magnitude_db" in paths
    assert "/frf/tire_only/hub_z/hub_z/phase_deg" in paths
    assert "/signals/force_n" in paths
    assert any(p.startswith("/rig/tire_wheel/") for p in paths)  # the tire's geoms
    assert any(p.startswith("/rig/road/") for p in paths)


def test_rig_show_animates_shapes_whose_joint_motion_moves_the_points_as_measured(tmp_path):
    """`rig show FILE --rerun OUT --ods F --modes A B`: a recording of the bodies moving in each
    shape (and a still of them); the joint motion behind a shape moves the file's 15 points by
    the measured response (least squares, here exact: the points see fewer freedoms than the
    model has); an ODS outside the file's lines is refused in one line."""
    from rig.cli import main
    from rig.io.store import read_frfs
    from rig.measure.labels import output_rows
    from rig.measure.linear import linearize
    from rig.model.build import settled_data
    from rig.shapes import joint_motion

    lin = tmp_path / "car.h5"
    argv = "linear assembled --option stinger=short --responses arms --f-min 5 --f-max 40 --df 0.1"
    assert main(argv.split() + ["--out", str(lin)]) == 0
    out = tmp_path / "shapes.rrd"
    assert (
        main(
            [
                "show",
                str(lin),
                "--no-png",
                "--rerun",
                str(out),
                "--ods",
                "13.4",
                "--modes",
                "10",
                "20",
            ]
        )
        == 0
    )
    paths = entity_paths(out)
    assert "/shapes/name" in paths and any(p.startswith("/rig/corner_upright/") for p in paths)
    assert (tmp_path / "shapes_shapes.png").stat().st_size > 0
    (item,) = read_frfs(lin).values()
    m = rig.build("assembled", stinger="short", friction=False)
    y = item.frf.to("receptance").H[85, :, 0]  # 13.5 Hz
    dq = joint_motion(m, item.frf.outputs, y)
    d = settled_data(m)
    ss = linearize(m, d)
    moved = np.array(
        [(M @ ss.C[r, : m.nv] @ dq)[0] for r, M in (output_rows(m, d, o) for o in item.frf.outputs)]
    )
    np.testing.assert_allclose(moved, y, rtol=1e-6, atol=1e-9 * np.abs(y).max())
    assert main(["show", str(lin), "--no-png", "--rerun", str(out), "--ods", "50"]) == 2

"""UFF export (via pyuff), for Simcenter Testlab, MEscope, pyFBS and SDynPy users: units (164),
the points' geometry (15, 2411, 82) and the FRFs and their coherence (58); `fbs.read_uff` reads the
FRFs back.

One function record per FRF entry: response node and direction from the output label, reference
node and direction from the input label (``"<point>:<axis>"``). The node of a point is the same
in every file (`UFF_NODES`; any other point gets ``1000 + crc32(name) % 9000``, refused if two
points of one file collide), axes x, y, z, rx, ry, rz are directions +1 ... +6 in the corner
frame (x forward, y left, z up). Every FRF this project writes is per force (or moment) on the
structure along the input's positive axis, whether a stinger pushes or a wire pulls, so the
reference direction is always positive (+3 for ``hub:z``). ID line 4 names the configuration and
the two labels, so nothing is lost to the numbering.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pyuff

from ..errors import StoreError
from ..measure.labels import ARM_POINTS
from .store import read_frfs

__all__ = ["export_uff", "point_positions_m", "uff_node", "UFF_NODES"]

_DIRECTION = {"x": 1, "y": 2, "z": 3, "rx": 4, "ry": 5, "rz": 6}
#: UFF specific data types: response quantity of the ordinate, force for the denominator.
_ORDINATE = {"receptance": 8, "mobility": 11, "accelerance": 12}
_FORCE = 13


#: The UFF node of every point the rig measures, fixed: one label is one node and direction in
#: every file (Testlab, MEscope, pyFBS and SDynPy match DOFs by node number).
UFF_NODES = {
    "hub": 1,
    "unsprung": 2,
    "sprung": 3,
    "plate": 4,
    "lca_chassis_front": 11,
    "lca_chassis_back": 12,
    "lca_hub_front": 13,
    "lca_hub_back": 14,
    "uca_chassis": 15,
    "uca_hub": 16,
}


def uff_node(point: str) -> int:
    """The UFF node of ``point``: `UFF_NODES`, or ``1000 + crc32(point) % 9000`` for any other."""
    import zlib

    return UFF_NODES.get(point, 1000 + zlib.crc32(point.encode()) % 9000)


def _node_dir(label: str, nodes: dict) -> tuple[int, int]:
    point, _, axis = label.rpartition(":")
    if axis not in _DIRECTION:
        point, axis = label, "z"  # a label without an axis: a point, along z
    node = uff_node(point)
    if nodes.setdefault(node, point) != point:
        raise StoreError(
            f"UFF export: points {nodes[node]!r} and {point!r} would share node {node}; rename one"
        )
    return node, _DIRECTION[axis]


#: Where each point sits (corner frame, m, the design pose): its site in the model files.
_POINT_SITES = {
    "hub": ("corner.xml", "hub"),
    "unsprung": ("corner.xml", "acc_unsprung"),
    "sprung": ("corner.xml", "acc_sprung"),
    "plate": ("rig.xml", "acc_plate"),
    **{p: ("corner.xml", f"acc_{p}") for p in ARM_POINTS},
}
#: The wireframe between the points (UFF82 trace lines), drawn where both ends are in a file.
_LINES = (
    ("plate", "sprung"),
    ("sprung", "lca_chassis_front"),
    ("sprung", "lca_chassis_back"),
    ("sprung", "uca_chassis"),
    ("lca_chassis_front", "lca_hub_front"),
    ("lca_chassis_back", "lca_hub_back"),
    ("uca_chassis", "uca_hub"),
    ("lca_hub_front", "unsprung"),
    ("lca_hub_back", "unsprung"),
    ("uca_hub", "unsprung"),
    ("unsprung", "hub"),
)
#: SI units of each quantity's ordinate, with its (length, force) exponents (UFF58 records 10-11).
_ORDINATE_UNITS = {
    ("receptance", False): ("m", 1),
    ("mobility", False): ("m/s", 1),
    ("accelerance", False): ("m/s^2", 1),
    ("receptance", True): ("rad", 0),
    ("mobility", True): ("rad/s", 0),
    ("accelerance", True): ("rad/s^2", 0),
}
_COHERENCE = 6


def point_positions_m(points) -> dict[str, np.ndarray]:
    """The design-pose position (corner frame, m) of each of ``points`` the model files place."""
    from ..model.spec_tools import load_spec, site_pos

    specs: dict = {}
    out = {}
    for p in points:
        if p in _POINT_SITES:
            file, site = _POINT_SITES[p]
            spec = specs.setdefault(file, load_spec(file))
            out[p] = np.asarray(site_pos(spec, site), float)
    return out


def _rotational(label: str) -> bool:
    return label.rpartition(":")[2] in ("rx", "ry", "rz")


def export_uff(h5_path: str | Path, uff_path: str | Path) -> int:
    """Write an FRF file as UFF: its units (dataset 164, SI), the geometry of its points (15 and
    2411: nodes, the readers that take one or the other; 82: the wireframe), each FRF entry (58, function type 4; SI unit labels and
    exponents, even abscissa where the lines are even, the estimator on ID line 5, H2 marked)
    and each stored coherence (58, function type 6). Returns the number of records."""
    groups = read_frfs(h5_path)
    uff_path = Path(uff_path)
    nodes: dict[int, str] = {}
    for item in groups.values():  # every label's node first: a collision is refused before writing
        for label in (*item.frf.outputs, *item.frf.inputs):
            _node_dir(label, nodes)
    # written beside, then moved in place: an existing file is replaced only by a complete one
    partial = uff_path.with_name(f".{uff_path.name}.partial")
    if partial.exists():
        partial.unlink()
    try:
        count = _write_uff(pyuff.UFF(str(partial)), groups, nodes)
        os.replace(partial, uff_path)
    finally:
        if partial.exists():
            partial.unlink()
    return count


def _write_uff(out, groups: dict, nodes: dict[int, str]) -> int:
    """The records of `export_uff`, into the pyuff file ``out``; returns their number."""
    out.write_sets(
        pyuff.prepare_164(
            units_code=1,
            units_description="SI: meter, newton",
            temp_mode=2,
            length=1.0,
            force=1.0,
            temp=1.0,
            temp_offset=273.15,
        ),
        mode="add",
    )
    count = 1
    placed = point_positions_m(nodes.values())
    if placed:
        numbers = [n for n, p in nodes.items() if p in placed]
        xyz = np.array([placed[nodes[n]] for n in numbers])
        for prepare in (pyuff.prepare_15, pyuff.prepare_2411):  # single and double precision
            out.write_sets(
                prepare(
                    node_nums=numbers,
                    def_cs=[0] * len(numbers),
                    disp_cs=[0] * len(numbers),
                    color=[1] * len(numbers),
                    x=xyz[:, 0],
                    y=xyz[:, 1],
                    z=xyz[:, 2],
                ),
                mode="add",
            )
            count += 1
        by_point = {p: n for n, p in nodes.items()}
        trace = []
        for a, b in _LINES:
            if a in placed and b in placed:
                trace += [by_point[a], by_point[b], 0]
        if trace:
            out.write_sets(
                pyuff.prepare_82(
                    trace_num=1,
                    n_nodes=len(trace),
                    color=1,
                    id="rig wireframe",
                    nodes=np.array(trace),
                ),
                mode="add",
            )
            count += 1
    for name, item in groups.items():
        frf = item.frf
        f = frf.frequency_hz
        steps = np.diff(f)
        even = bool(steps.size and np.allclose(steps, steps[0], rtol=1e-9, atol=0))
        h2 = name.endswith("_H2") or (item.estimator or "").startswith("H2")
        estimator = ("H2" if h2 else "") + (f" {item.estimator}" if item.estimator else "")
        for i, o in enumerate(frf.outputs):
            rsp_node, rsp_dir = _node_dir(o, nodes)
            for j, inp in enumerate(frf.inputs):
                ref_node, ref_dir = _node_dir(inp, nodes)
                unit, length_exp = _ORDINATE_UNITS[(frf.quantity, _rotational(o))]
                moment = _rotational(inp)
                common = dict(
                    binary=1,  # 58b: the doubles as they are (ASCII keeps 12 digits)
                    id2="virtual shaker rig",
                    id3=name,
                    id4=f"config={name} output={o} input={inp}",
                    id5=estimator.strip()[:80],
                    ver_num=0,
                    load_case_id=0,
                    rsp_ent_name=name[:10],
                    rsp_node=rsp_node,
                    rsp_dir=rsp_dir,
                    ref_ent_name=name[:10],
                    ref_node=ref_node,
                    ref_dir=ref_dir,
                    num_pts=f.size,
                    abscissa_spacing=1 if even else 0,
                    abscissa_min=float(f[0]),
                    abscissa_inc=float(steps[0]) if even else 0.0,
                    abscissa_spec_data_type=18,
                    abscissa_len_unit_exp=0,
                    abscissa_force_unit_exp=0,
                    abscissa_temp_unit_exp=0,
                    abscissa_axis_units_lab="Hz",
                    x=f,
                )
                record = pyuff.prepare_58(
                    id1=f"{'H2 ' if h2 else ''}{frf.quantity} {o} / {inp}",
                    func_type=4,
                    ord_data_type=6,  # complex, double precision
                    ordinate_spec_data_type=_ORDINATE[frf.quantity],
                    ordinate_len_unit_exp=length_exp,
                    ordinate_force_unit_exp=0,
                    ordinate_temp_unit_exp=0,
                    ordinate_axis_units_lab=unit,
                    orddenom_spec_data_type=_FORCE,
                    orddenom_len_unit_exp=1 if moment else 0,
                    orddenom_force_unit_exp=1,
                    orddenom_temp_unit_exp=0,
                    orddenom_axis_units_lab="N m" if moment else "N",
                    data=frf.H[:, i, j].astype(complex),
                    **common,
                )
                record.update(  # the axes' names (pyuff writes them, prepare_58 does not take them)
                    abscissa_axis_lab="frequency",
                    ordinate_axis_lab=frf.quantity,
                    orddenom_axis_lab="moment" if moment else "force",
                )
                out.write_sets(record, mode="add")
                count += 1
                if item.coherence is not None:
                    out.write_sets(
                        pyuff.prepare_58(
                            id1=f"coherence {o} / {inp}",
                            func_type=_COHERENCE,
                            ord_data_type=4,  # real, double precision
                            ordinate_spec_data_type=0,
                            ordinate_len_unit_exp=0,
                            ordinate_force_unit_exp=0,
                            ordinate_temp_unit_exp=0,
                            ordinate_axis_units_lab="",
                            orddenom_spec_data_type=0,
                            orddenom_len_unit_exp=0,
                            orddenom_force_unit_exp=0,
                            orddenom_temp_unit_exp=0,
                            orddenom_axis_units_lab="",
                            data=np.asarray(item.coherence[:, i, j], float),
                            **common,
                        ),
                        mode="add",
                    )
                    count += 1
    return count

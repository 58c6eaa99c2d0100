"""Reading FRFs from Universal File Format dataset 58 (UFF58) files: a real rig's measurements
(Simcenter Testlab, SDynPy, pyFBS, MEscope exports) or this project's own, into labelled `FRF`s
that `couple` and `decouple` take.

Each FRF record (function type 4) is one entry: its response node and direction, its reference
node and direction. A label is ``"<point>:<axis>"``: the point from ``nodes`` (node number ->
point name) or the node number itself, the axis from the direction (1 ... 6: x, y, z, rx, ry,
rz); a record along a negative direction is turned to the positive axis (its sign flipped), so
every FRF is per force along its input's positive axis. A record whose fourth ID line says
``output=<label> input=<label>`` (what this project writes) takes those labels. Records are
gathered into one FRF per ID line 3 (a group name) and quantity, which must hold every output
for every input on one frequency axis. Needs pyuff (imported when called).
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from .errors import FBSError, FrequencyAxisError, ShapeError
from .frf import FRF

__all__ = ["read_uff", "read_uff_coherence", "UFF_AXES", "UFF_QUANTITIES"]

#: UFF direction numbers of the axes (their negatives point the other way).
UFF_AXES = {1: "x", 2: "y", 3: "z", 4: "rx", 5: "ry", 6: "rz"}
#: UFF ordinate specific data types of the three FRF quantities.
UFF_QUANTITIES = {8: "receptance", 11: "mobility", 12: "accelerance"}
_FRF_FUNCTION = 4
_COHERENCE_FUNCTION = 6
_OURS = re.compile(r"output=(\S+) input=(\S+)")


def _records(path: Path) -> list[dict]:
    try:
        import pyuff
    except ImportError as err:  # pragma: no cover - pyuff is a dependency of the project
        raise FBSError("reading UFF needs pyuff (pip install pyuff)") from err
    if not path.is_file():
        raise FBSError(f"{path}: no such file")
    try:
        sets = pyuff.UFF(str(path)).read_sets()
    except Exception as err:  # pyuff raises whatever its parser meets
        sets = _read_padded(pyuff, path, err)
    return sets if isinstance(sets, list) else [sets]


_NUMBERS_ONLY = re.compile(rb"^[ \t0-9.EeDd+-]+\r?\n?$")


def _read_padded(pyuff, path: Path, err: Exception):
    """pyuff again on a copy whose numeric lines lose their trailing blanks: writers that pad
    every line to 80 columns (SDynPy) end a short data line in blanks that pyuff's fixed-width
    fields cannot parse. A binary (58b) file is not touched."""
    import tempfile

    def refused():
        return FBSError(f"{path}: not a readable UFF file ({err.__class__.__name__}: {err})")

    raw = path.read_bytes()
    if b"\x00" in raw:
        raise refused()
    lines = [
        (line.rstrip() + b"\n") if _NUMBERS_ONLY.match(line) else line
        for line in raw.splitlines(keepends=True)
    ]
    with tempfile.TemporaryDirectory() as folder:
        copy = Path(folder) / path.name
        copy.write_bytes(b"".join(lines))
        try:
            return pyuff.UFF(str(copy)).read_sets()
        except Exception:
            raise refused() from None


def _label(node: int, direction: int, nodes: Mapping[int, str] | None) -> tuple[str, float]:
    axis = UFF_AXES.get(abs(int(direction)))
    if axis is None:
        raise FBSError(f"UFF direction {direction} of node {node} is not one of +/-1 ... 6")
    point = nodes.get(int(node), str(node)) if nodes else str(node)
    return f"{point}:{axis}", 1.0 if direction > 0 else -1.0


def _gather(path: Path, nodes, function: int) -> dict[tuple[str, str], dict]:
    """The records of one function type, by (group, quantity): their axis and entries."""
    entries: dict[tuple[str, str], dict] = {}
    for rec in _records(path):
        if int(rec.get("type", 0)) != 58 or int(rec.get("func_type", 0)) != function:
            continue
        if function == _FRF_FUNCTION:
            quantity = UFF_QUANTITIES.get(int(rec.get("ordinate_spec_data_type", -1)))
            if quantity is None:
                raise FBSError(
                    f"{path}: an FRF record of ordinate type {rec.get('ordinate_spec_data_type')} "
                    f"({str(rec.get('id1', '')).strip()!r}); readable: displacement (8), velocity "
                    "(11), acceleration (12) per force"
                )
        else:
            quantity = ""
        ours = _OURS.search(str(rec.get("id4", "")))
        if ours:
            (out, inp), sign = ours.groups(), 1.0
        else:
            out, s_out = _label(rec["rsp_node"], rec["rsp_dir"], nodes)
            inp, s_in = _label(rec["ref_node"], rec["ref_dir"], nodes)
            sign = s_out * s_in if function == _FRF_FUNCTION else 1.0
        group = str(rec.get("id3", "")).strip() or "uff"
        entry = entries.setdefault((group, quantity), {"x": None, "data": {}})
        x = np.asarray(rec["x"], float)
        if entry["x"] is None:
            entry["x"] = x
        elif x.shape != entry["x"].shape or not np.allclose(x, entry["x"], rtol=1e-9, atol=0):
            raise FrequencyAxisError(
                f"{path}: group {group!r} holds records on different frequency axes "
                f"({out} / {inp} differs)"
            )
        if (out, inp) in entry["data"]:
            raise FBSError(f"{path}: group {group!r} holds {out} / {inp} twice")
        entry["data"][(out, inp)] = sign * np.asarray(rec["data"])
    return entries


def read_uff(path: str | Path, *, nodes: Mapping[int, str] | None = None) -> dict[str, FRF]:
    """The FRFs of a UFF58 file, ``{group: FRF}`` (group: ID line 3, with the quantity appended
    where one group holds several); ``nodes`` names the points of node numbers."""
    path = Path(path)
    entries = _gather(path, nodes, _FRF_FUNCTION)
    if not entries:
        raise FBSError(f"{path}: no FRF records (UFF58, function type 4)")
    groups = [g for g, _ in entries]
    out_frfs = {}
    for (group, quantity), entry in entries.items():
        outputs = list(dict.fromkeys(o for o, _ in entry["data"]))
        inputs = list(dict.fromkeys(i for _, i in entry["data"]))
        H = np.empty((entry["x"].size, len(outputs), len(inputs)), complex)
        for a, o in enumerate(outputs):
            for b, i in enumerate(inputs):
                if (o, i) not in entry["data"]:
                    raise ShapeError(
                        f"{path}: group {group!r} has no record of {o} / {i}: an FRF matrix "
                        "needs every output for every input"
                    )
                H[:, a, b] = entry["data"][(o, i)]
        name = f"{group}_{quantity}" if groups.count(group) > 1 else group
        out_frfs[name] = FRF(entry["x"], H, outputs, inputs, quantity)
    return out_frfs


def read_uff_coherence(
    path: str | Path, frfs: Mapping[str, FRF], *, nodes: Mapping[int, str] | None = None
) -> dict[str, np.ndarray | None]:
    """The coherence records (UFF58, function type 6) of `read_uff`'s FRFs, ``{group: (n_freq,
    n_out, n_in)}`` on each FRF's lines, outputs and inputs; None for a group with no complete
    set of them."""
    path = Path(path)
    records = {g: e for (g, _), e in _gather(path, nodes, _COHERENCE_FUNCTION).items()}
    out: dict[str, np.ndarray | None] = {}
    for name, frf in frfs.items():
        group, _, suffix = name.rpartition("_")
        entry = records.get(name) or (
            records.get(group) if suffix in UFF_QUANTITIES.values() else None
        )
        if entry is None or entry["x"].shape != frf.frequency_hz.shape:
            out[name] = None
            continue
        pairs = [(o, i) for o in frf.outputs for i in frf.inputs]
        if not all(p in entry["data"] for p in pairs):
            out[name] = None
            continue
        out[name] = np.array(
            [[np.real(entry["data"][(o, i)]) for i in frf.inputs] for o in frf.outputs]
        ).transpose(2, 0, 1)
    return out

"""Acclaim ASF skeleton + AMC motion reader (HDM05 and CMU style).

Each ASF bone becomes a joint placed at the bone's start (like the BVH conversions of the same
data), so that every reader returns the same SourceMotion. With C the bone's `axis` frame and M
its AMC rotation, the joint's local rotation in a world-aligned rest is C·M·C⁻¹; lengths are
converted to metres by the `:units length` factor (1/length inches per unit).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..core.rotations import euler_to_matrix
from .source import MocapFormatError, SourceMotion
from .textfile import parse_floats, read_text_lines

_INCH = 0.0254
_DOFS = ("rx", "ry", "rz", "tx", "ty", "tz", "l")


def _acclaim_rotation(angles: np.ndarray, order: str) -> np.ndarray:
    """Acclaim applies the listed axes in order to a vector: "XYZ" means Rz·Ry·Rx."""
    return euler_to_matrix(angles[..., ::-1], order[::-1])


class _Bone:
    def __init__(self, name: str):
        self.name = name
        self.direction = np.zeros(3)
        self.length = 0.0
        self.axis = np.eye(3)
        self.dof: list[str] = []


def read_asf(path: str | Path) -> tuple[dict, dict[str, _Bone], dict[str, list[str]]]:
    path = str(path)
    lines = read_text_lines(path)
    root = {"order": ["TX", "TY", "TZ", "RX", "RY", "RZ"], "axis": "XYZ", "position": np.zeros(3), "orientation": np.zeros(3)}
    units = {"length": 1.0, "angle": "deg"}
    bones: dict[str, _Bone] = {}
    hierarchy: dict[str, list[str]] = {}
    section, bone = None, None
    for i, raw in enumerate(lines):
        lineno, tokens = i + 1, raw.split("#")[0].split()
        if not tokens:
            continue
        key = tokens[0]
        if key.startswith(":"):
            section = key
            if key == ":name" or key == ":version":
                section = None
            continue
        if section == ":units":
            if key == "length":
                units["length"] = parse_floats(tokens[1:2], path, lineno)[0]
            elif key == "angle":
                units["angle"] = tokens[1].lower()
        elif section == ":root":
            if key == "order":
                root["order"] = [t.upper() for t in tokens[1:]]
            elif key == "axis":
                root["axis"] = tokens[1].upper()
            elif key in ("position", "orientation"):
                root[key] = np.array(parse_floats(tokens[1:4], path, lineno))
        elif section == ":bonedata":
            if key == "begin":
                bone = _Bone("")
            elif key == "end":
                if bone is None or not bone.name:
                    raise MocapFormatError(path, "bone without a name", lineno)
                bones[bone.name] = bone
                bone = None
            elif bone is None:
                raise MocapFormatError(path, f"{key!r} outside begin/end in :bonedata", lineno)
            elif key == "name":
                bone.name = tokens[1]
            elif key == "direction":
                bone.direction = np.array(parse_floats(tokens[1:4], path, lineno))
            elif key == "length":
                bone.length = parse_floats(tokens[1:2], path, lineno)[0]
            elif key == "axis":
                if len(tokens) != 5:
                    raise MocapFormatError(path, "axis needs three angles and an order", lineno)
                bone.axis = _acclaim_rotation(np.array(parse_floats(tokens[1:4], path, lineno)), tokens[4].upper())
            elif key == "dof":
                bad = [d for d in tokens[1:] if d.lower() not in _DOFS]
                if bad:
                    raise MocapFormatError(path, f"unknown channel name {bad[0]!r}", lineno)
                bone.dof = [d.lower() for d in tokens[1:]]
        elif section == ":hierarchy":
            if key not in ("begin", "end"):
                hierarchy.setdefault(key, []).extend(tokens[1:])
    if not bones:
        raise MocapFormatError(path, "no :bonedata: not an ASF skeleton")
    if not hierarchy:
        raise MocapFormatError(path, "missing :hierarchy")
    for parent, kids in hierarchy.items():
        for name in [parent, *kids]:
            if name != "root" and name not in bones:
                raise MocapFormatError(path, f"hierarchy names unknown bone {name!r}")
    return {"root": root, "units": units}, bones, hierarchy


def read_amc(asf_path: str | Path, amc_path: str | Path, fps: float = 120.0) -> SourceMotion:
    header, bones, hierarchy = read_asf(asf_path)
    amc_path = str(amc_path)
    to_m = _INCH / header["units"]["length"]
    angle_deg = header["units"]["angle"].startswith("deg")

    names, parents, offsets, end_sites, vectors = ["root"], [-1], [np.zeros(3)], [False], {"root": np.zeros(3)}
    axes = {"root": _acclaim_rotation(header["root"]["orientation"], header["root"]["axis"])}

    def add(name: str, parent: str) -> None:
        b = bones[name]
        names.append(name)
        parents.append(names.index(parent))
        offsets.append(vectors[parent] if parent != "root" else header["root"]["position"] * to_m)
        end_sites.append(False)
        vectors[name] = b.direction / max(np.linalg.norm(b.direction), 1e-12) * b.length * to_m
        axes[name] = b.axis
        for child in hierarchy.get(name, []):
            add(child, name)
        if not hierarchy.get(name):
            names.append(f"{name}_end")
            parents.append(names.index(name))
            offsets.append(vectors[name])
            end_sites.append(True)

    for child in hierarchy.get("root", []):
        add(child, "root")

    values, angle_deg = _read_amc_frames(amc_path, bones, header["root"]["order"], angle_deg)
    frames = len(values)
    rotations = np.broadcast_to(np.eye(3), (frames, len(names), 3, 3)).copy()
    offsets_arr = np.array(offsets)
    translations = np.broadcast_to(offsets_arr, (frames, len(names), 3)).copy()
    root_order = header["root"]["order"]
    root_vals = np.array([v["root"] for v in values])
    rot_cols = [k for k, c in enumerate(root_order) if c.startswith("R")]
    c_root = axes["root"]
    if not angle_deg:
        root_vals[:, rot_cols] = np.rad2deg(root_vals[:, rot_cols])
    m_root = _acclaim_rotation(root_vals[:, rot_cols], "".join(root_order[k][1] for k in rot_cols))
    rotations[:, 0] = c_root @ m_root @ c_root.T
    for k, c in enumerate(root_order):
        if c.startswith("T"):
            translations[:, 0, "XYZ".index(c[1])] = root_vals[:, k] * to_m + header["root"]["position"]["XYZ".index(c[1])] * to_m
    for j, name in enumerate(names):
        if name == "root" or end_sites[j] or not bones[name].dof:
            continue
        dof = bones[name].dof
        rot_dof = [d for d in dof if d.startswith("r")]
        if not rot_dof:
            continue
        vals = np.array([v[name] for v in values])
        ang = vals[:, [dof.index(d) for d in rot_dof]]
        m = _acclaim_rotation(ang if angle_deg else np.rad2deg(ang), "".join(d[1].upper() for d in rot_dof))
        c = axes[name]
        rotations[:, j] = c @ m @ c.T
    return SourceMotion(path=amc_path, names=names, parents=parents, offsets=offsets_arr, rotations=rotations,
                        translations=translations, fps=fps, end_sites=end_sites)


def _read_amc_frames(path: str, bones: dict[str, _Bone], root_order: list[str],
                     angle_deg: bool) -> tuple[list[dict[str, list[float]]], bool]:
    """Per frame, each bone's values; and whether angles are degrees (:DEGREES/:RADIANS win)."""
    lines = read_text_lines(path)
    expected = {name: len(b.dof) for name, b in bones.items() if b.dof}
    expected["root"] = len(root_order)
    frames: list[dict[str, list[float]]] = []
    frame_line = 0
    for i, raw in enumerate(lines):
        lineno, tokens = i + 1, raw.split()
        if not tokens or tokens[0].startswith("#") or tokens[0].startswith(":"):
            if tokens and tokens[0].upper() == ":RADIANS":
                angle_deg = False
            continue
        if len(tokens) == 1 and tokens[0].isdigit():
            _check_frame(path, frames, expected, frame_line)
            if int(tokens[0]) != len(frames) + 1:
                raise MocapFormatError(path, f"frame number {tokens[0]} out of sequence (expected {len(frames) + 1})", lineno)
            frames.append({})
            frame_line = lineno
            continue
        if not frames:
            raise MocapFormatError(path, f"data before the first frame number: {tokens[0]!r}", lineno)
        name = tokens[0]
        if name not in expected:
            raise MocapFormatError(path, f"unknown bone {name!r} (not in the ASF, or it has no dof)", lineno)
        vals = parse_floats(tokens[1:], path, lineno)
        if len(vals) != expected[name]:
            raise MocapFormatError(path, f"wrong value count for {name}: {len(vals)}, the ASF gives it {expected[name]} dof", lineno)
        if not np.all(np.isfinite(vals)):
            raise MocapFormatError(path, "non-finite value (nan or inf)", lineno)
        frames[-1][name] = vals
    if not frames:
        raise MocapFormatError(path, "zero frames")
    _check_frame(path, frames, expected, frame_line, last=True)
    return frames, angle_deg


def _check_frame(path: str, frames: list[dict], expected: dict[str, int], lineno: int, last: bool = False) -> None:
    if not frames:
        return
    missing = sorted(set(expected) - set(frames[-1]))
    if missing:
        what = "truncated AMC: last frame" if last else f"frame {len(frames)}"
        raise MocapFormatError(path, f"{what} lacks bones: {', '.join(missing)}", lineno)

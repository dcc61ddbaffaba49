"""BVH reader: any channel order, position channels on any joint, End Sites, .gz transparently."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..core.rotations import euler_to_matrix
from .source import MocapFormatError, SourceMotion
from .textfile import parse_floats, read_text_lines

_CHANNELS = {"Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation", "Zrotation"}


def read_bvh(path: str | Path) -> SourceMotion:
    path = str(path)
    lines = read_text_lines(path)
    parser = _HierarchyParser(path, lines)
    parser.parse()
    values, fps = _read_motion(path, lines, parser.next_line, parser.channel_count)
    return _build_motion(path, parser, values, fps)


class _HierarchyParser:
    """Reads HIERARCHY up to MOTION; records joints and each joint's channel slice."""

    def __init__(self, path: str, lines: list[str]):
        self.path, self.lines = path, lines
        self.names: list[str] = []
        self.parents: list[int] = []
        self.offsets: list[list[float]] = []
        self.end_sites: list[bool] = []
        self.channels: list[list[str]] = []
        self.channel_start: list[int] = []
        self.channel_count = 0
        self.next_line = 0

    def parse(self) -> None:
        i = self._skip_blank(0)
        if i >= len(self.lines) or self.lines[i].split()[0] != "HIERARCHY":
            raise MocapFormatError(self.path, "missing HIERARCHY: not a BVH file", i + 1 if i < len(self.lines) else None)
        stack: list[int] = []
        i += 1
        while i < len(self.lines):
            tokens = self.lines[i].split()
            lineno = i + 1
            i += 1
            if not tokens:
                continue
            key = tokens[0]
            if key in ("ROOT", "JOINT"):
                if key == "ROOT" and stack:
                    raise MocapFormatError(self.path, "ROOT inside another joint", lineno)
                self._add_joint(" ".join(tokens[1:]) or f"joint{len(self.names)}", stack, False)
            elif key == "End":
                if not stack:
                    raise MocapFormatError(self.path, "End Site outside any joint", lineno)
                self._add_joint(f"{self.names[stack[-1]]}_end", stack, True)
            elif key == "{":
                if not self.names or (stack and stack[-1] == len(self.names) - 1):
                    raise MocapFormatError(self.path, "unexpected '{'", lineno)
                stack.append(len(self.names) - 1)
            elif key == "}":
                if not stack:
                    raise MocapFormatError(self.path, "unbalanced '}'", lineno)
                stack.pop()
            elif key == "OFFSET":
                self._current(stack, lineno)
                vals = parse_floats(tokens[1:], self.path, lineno)
                if len(vals) != 3:
                    raise MocapFormatError(self.path, f"OFFSET needs 3 values, got {len(vals)}", lineno)
                self.offsets[stack[-1]] = vals
            elif key == "CHANNELS":
                j = self._current(stack, lineno)
                self._set_channels(j, tokens, lineno)
            elif key == "MOTION":
                if stack:
                    raise MocapFormatError(self.path, "MOTION before the HIERARCHY closed its braces", lineno)
                self.next_line = i
                break
            else:
                raise MocapFormatError(self.path, f"unexpected {key!r} in HIERARCHY", lineno)
        else:
            raise MocapFormatError(self.path, "no MOTION block (file ends inside HIERARCHY)", len(self.lines))
        if not self.names:
            raise MocapFormatError(self.path, "HIERARCHY has no joints")

    def _add_joint(self, name: str, stack: list[int], end_site: bool) -> None:
        self.names.append(name)
        self.parents.append(stack[-1] if stack else -1)
        self.offsets.append([0.0, 0.0, 0.0])
        self.end_sites.append(end_site)
        self.channels.append([])
        self.channel_start.append(self.channel_count)

    def _current(self, stack: list[int], lineno: int) -> int:
        if not stack:
            raise MocapFormatError(self.path, "OFFSET or CHANNELS outside a joint", lineno)
        return stack[-1]

    def _set_channels(self, j: int, tokens: list[str], lineno: int) -> None:
        try:
            count = int(tokens[1])
        except (IndexError, ValueError):
            raise MocapFormatError(self.path, "CHANNELS needs a count", lineno) from None
        names = tokens[2:]
        if len(names) != count:
            raise MocapFormatError(self.path, f"CHANNELS says {count} but lists {len(names)}", lineno)
        for name in names:
            if name not in _CHANNELS:
                raise MocapFormatError(self.path, f"unknown channel name {name!r}", lineno)
        if self.end_sites[j]:
            raise MocapFormatError(self.path, "End Site cannot have CHANNELS", lineno)
        self.channels[j] = names
        self.channel_start[j] = self.channel_count
        self.channel_count += count

    def _skip_blank(self, i: int) -> int:
        while i < len(self.lines) and not self.lines[i].strip():
            i += 1
        return i


def _read_motion(path: str, lines: list[str], start: int, channel_count: int) -> tuple[np.ndarray, float]:
    frames = frame_time = None
    i = start
    for key in ("Frames:", "Frame Time:"):
        while i < len(lines) and not lines[i].strip():
            i += 1
        if i >= len(lines) or not lines[i].strip().startswith(key):
            raise MocapFormatError(path, f"truncated MOTION block: expected '{key}'", min(i + 1, len(lines)))
        text = lines[i].strip()[len(key):].strip()
        try:
            value = float(text)
        except ValueError:
            raise MocapFormatError(path, f"non-numeric value {text!r} after '{key}'", i + 1) from None
        if key == "Frames:":
            if value != int(value) or value < 0:
                raise MocapFormatError(path, f"Frames must be a whole number, got {text!r}", i + 1)
            frames = int(value)
        else:
            frame_time = value
        i += 1
    if frames == 0:
        raise MocapFormatError(path, "zero frames", i)
    if not frame_time or frame_time <= 0:
        raise MocapFormatError(path, f"Frame Time must be positive, got {frame_time}", i)
    rows: list[list[str]] = []
    row_lines: list[int] = []
    for k in range(i, len(lines)):
        tokens = lines[k].split()
        if tokens:
            rows.append(tokens)
            row_lines.append(k + 1)
    for tokens, lineno in zip(rows, row_lines):
        if len(tokens) != channel_count:
            if lineno == row_lines[-1] and len(tokens) < channel_count and len(rows) <= frames:
                raise MocapFormatError(path, f"truncated MOTION block: last row has {len(tokens)} of {channel_count} values", lineno)
            raise MocapFormatError(path, f"wrong value count: {len(tokens)} values, the HIERARCHY has {channel_count} channels", lineno)
    if len(rows) < frames:
        raise MocapFormatError(path, f"truncated MOTION block: Frames says {frames} but there are {len(rows)} rows", row_lines[-1] if rows else i)
    if len(rows) > frames:
        raise MocapFormatError(path, f"Frames says {frames} but there are {len(rows)} rows", row_lines[frames])
    try:
        values = np.array(rows, dtype=np.float64).reshape(frames, channel_count)
    except ValueError:
        for tokens, lineno in zip(rows, row_lines):
            parse_floats(tokens, path, lineno)
        raise
    if not np.all(np.isfinite(values)):
        bad = int(np.argwhere(~np.isfinite(values))[0, 0])
        raise MocapFormatError(path, "non-finite value (nan or inf)", row_lines[bad])
    return values, 1.0 / frame_time


def _build_motion(path: str, h: _HierarchyParser, values: np.ndarray, fps: float) -> SourceMotion:
    frames, joints = values.shape[0], len(h.names)
    offsets = np.array(h.offsets, dtype=np.float64)
    rotations = np.broadcast_to(np.eye(3), (frames, joints, 3, 3)).copy()
    translations = np.broadcast_to(offsets, (frames, joints, 3)).copy()
    for j, chans in enumerate(h.channels):
        start = h.channel_start[j]
        rot_cols = [start + k for k, c in enumerate(chans) if c.endswith("rotation")]
        order = "".join(c[0] for c in chans if c.endswith("rotation"))
        if order:
            rotations[:, j] = euler_to_matrix(values[:, rot_cols], order)
        for k, c in enumerate(chans):
            if c.endswith("position"):
                translations[:, j, "XYZ".index(c[0])] = values[:, start + k]
    return SourceMotion(path=path, names=h.names, parents=h.parents, offsets=offsets,
                        rotations=rotations, translations=translations, fps=fps, end_sites=h.end_sites)

"""Reading mocap text files, gzip-compressed or not, with errors that name the file."""
from __future__ import annotations

import gzip
from pathlib import Path

from .source import MocapFormatError


def read_text_lines(path: str | Path) -> list[str]:
    """The file's lines; a gzip stream is detected by its magic bytes, not its name."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as err:
        raise MocapFormatError(str(path), f"cannot read file: {err.strerror}") from None
    if raw[:2] == b"\x1f\x8b":
        try:
            raw = gzip.decompress(raw)
        except (OSError, EOFError) as err:
            raise MocapFormatError(str(path), f"corrupt gzip stream: {err}") from None
    return raw.decode("utf-8", errors="replace").splitlines()


def parse_floats(tokens: list[str], path: str, line: int) -> list[float]:
    try:
        return [float(t) for t in tokens]
    except ValueError:
        bad = next(t for t in tokens if not _is_float(t))
        raise MocapFormatError(path, f"non-numeric value {bad!r}", line) from None


def _is_float(token: str) -> bool:
    try:
        float(token)
        return True
    except ValueError:
        return False

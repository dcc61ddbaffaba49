"""A parsed mocap clip in its own skeleton, before retargeting: what every reader returns."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


class MocapFormatError(ValueError):
    """A mocap file that cannot be read; names the file and, where known, the line."""

    def __init__(self, path: str, message: str, line: int | None = None):
        where = f"{path}:{line}" if line is not None else str(path)
        super().__init__(f"{where}: {message}")
        self.path, self.line, self.reason = str(path), line, message


@dataclass
class SourceMotion:
    """Joints in depth-first order (parents before children); end sites are joints too.

    Rest pose = all local rotations identity, each joint at `offsets` from its parent, in the
    file's units. Per frame: local rotations (F, J, 3, 3) and local translations (F, J, 3), which
    equal the offsets except where the file has position channels.
    """

    path: str
    names: list[str]
    parents: list[int]
    offsets: np.ndarray
    rotations: np.ndarray
    translations: np.ndarray
    fps: float
    end_sites: list[bool] = field(default_factory=list)

    @property
    def frames(self) -> int:
        return self.rotations.shape[0]

    def forward_kinematics(self, rotations: np.ndarray | None = None,
                           translations: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Global rotations (F, J, 3, 3) and positions (F, J, 3) of every joint."""
        rot = self.rotations if rotations is None else rotations
        trans = self.translations if translations is None else translations
        glob_r = np.empty_like(rot)
        glob_p = np.empty(rot.shape[:-1], dtype=rot.dtype)
        for j, p in enumerate(self.parents):
            if p < 0:
                glob_r[:, j] = rot[:, j]
                glob_p[:, j] = trans[:, j]
            else:
                glob_r[:, j] = glob_r[:, p] @ rot[:, j]
                glob_p[:, j] = glob_p[:, p] + np.einsum("fij,fj->fi", glob_r[:, p], trans[:, j])
        return glob_r, glob_p

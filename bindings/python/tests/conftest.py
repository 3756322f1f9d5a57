"""Shared helpers: the sample office's path and tiny readers for its OBJ and material files."""

from __future__ import annotations

import os
import re
from pathlib import Path
from typing import Optional

ROOT = Path(__file__).resolve().parents[3]
OFFICE = ROOT / "samples" / "office"


def cli_path() -> Optional[Path]:
    """The solstice command line built with the library under test: beside it, or one folder
    up when the library is the one `cargo test` leaves in target/<profile>/deps/ (as test.sh
    passes it). None when there is none."""
    lib_dir = Path(os.environ["SOLSTICE_LIB"]).resolve().parent
    return next((d / "solstice" for d in (lib_dir, lib_dir.parent) if (d / "solstice").exists()), None)


def read_obj_groups(path: Path):
    """Read a triangulated OBJ (``v``, ``f``, ``usemtl``; faces as ``a b c`` or ``a/b/c``) into
    ``[(material, vertices N×3 list, triangles M×3 list), ...]``: one entry per run of faces
    sharing a ``usemtl``, each with its own compact vertex list."""
    vertices: list[tuple[float, float, float]] = []
    groups: list[tuple[str, list]] = []
    material = None
    for line in path.read_text().splitlines():
        words = line.split()
        if not words or words[0].startswith("#"):
            continue
        if words[0] == "v":
            vertices.append(tuple(float(w) for w in words[1:4]))
        elif words[0] == "usemtl":
            material = words[1]
            groups.append((material, []))
        elif words[0] == "f":
            idx = [int(w.split("/")[0]) for w in words[1:]]
            idx = [i - 1 if i > 0 else len(vertices) + i for i in idx]  # 1-based or negative
            for k in range(1, len(idx) - 1):  # fan (the office's faces are triangles already)
                groups[-1][1].append((idx[0], idx[k], idx[k + 1]))
    out = []
    for material, faces in groups:
        remap: dict[int, int] = {}
        local_vertices = []
        tris = []
        for face in faces:
            t = []
            for i in face:
                if i not in remap:
                    remap[i] = len(local_vertices)
                    local_vertices.append(vertices[i])
                t.append(remap[i])
            tris.append(tuple(t))
        out.append((material, local_vertices, tris))
    return out


def read_rad_definitions(path: Path) -> list[str]:
    """Split a RADIANCE material file into one text per primitive (``mod type name`` followed
    by its three argument lists), comments dropped."""
    text = re.sub(r"#.*", "", path.read_text())
    words = text.split()
    defs = []
    i = 0
    while i < len(words):
        start = i
        i += 3
        n_str = int(words[i])
        i += 1 + n_str
        n_int = int(words[i])
        i += 1 + n_int
        n_real = int(words[i])
        i += 1 + n_real
        defs.append(" ".join(words[start:i]))
    return defs

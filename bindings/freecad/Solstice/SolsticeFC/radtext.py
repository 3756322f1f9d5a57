"""Just enough RADIANCE syntax to handle a user's ``SolsticeMaterial`` text: split it into its
primitives and find the name an object's surfaces must use (the last primitive's identifier).
No physics: the library reads the text itself."""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import List, Optional

_TOKEN = re.compile(r"\S+")


@dataclass
class Primitive:
    """One primitive of a RADIANCE text: its identifier, and character spans (start, end) of
    the whole primitive and of the identifier within the text."""

    name: str
    span: tuple
    name_span: tuple


class RadSyntaxError(ValueError):
    pass


def _tokens(text: str):
    """(token, start, end) for each token, skipping ``#`` comments to the end of the line."""
    out = []
    for line in re.finditer(r"[^\n]*\n?", text):
        base, body = line.start(), line.group(0)
        for m in _TOKEN.finditer(body):
            if m.group(0).startswith("#"):
                break
            out.append((m.group(0), base + m.start(), base + m.end()))
    return out


def primitives(text: str) -> List[Primitive]:
    """The primitives of ``text`` in order. Raises :class:`RadSyntaxError` (with what is
    wrong) for text that is not a sequence of ``modifier type name`` + argument lists."""
    toks = _tokens(text)
    if any(t[0].startswith("!") for t in toks):
        raise RadSyntaxError("'!command' lines are not allowed in a material text")
    out, i = [], 0
    while i < len(toks):
        if i + 2 >= len(toks):
            raise RadSyntaxError(f"incomplete primitive at '{toks[i][0]}'")
        start = toks[i][1]
        kind, (name, ns, ne) = toks[i + 1][0], toks[i + 2]
        i += 3
        if kind == "alias":  # "mod alias name reference": no argument counts
            i += 1
        else:
            for _ in range(3):  # string, integer and real argument lists
                if i >= len(toks):
                    raise RadSyntaxError(f"primitive '{name}' ends before its arguments")
                try:
                    n = int(toks[i][0])
                except ValueError:
                    raise RadSyntaxError(f"primitive '{name}': expected an argument count, got '{toks[i][0]}'") from None
                if n < 0 or i + n >= len(toks):
                    raise RadSyntaxError(f"primitive '{name}' has fewer arguments than it declares")
                i += 1 + n
        end = toks[min(i, len(toks)) - 1][2]
        out.append(Primitive(name, (start, end), (ns, ne)))
    return out


def material_name(text: str) -> Optional[str]:
    """The name surfaces use for this material text: the last primitive's identifier."""
    prims = primitives(text)
    return prims[-1].name if prims else None


def rename_last(text: str, new_name: str) -> str:
    """``text`` with its last primitive renamed (for two different texts that use one name)."""
    p = primitives(text)[-1]
    a, b = p.name_span
    return text[:a] + new_name + text[b:]


def split(text: str) -> List[str]:
    """Each primitive's own text, in order (the library defines materials one at a time)."""
    return [text[p.span[0] : p.span[1]] for p in primitives(text)]

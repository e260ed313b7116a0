"""Small helpers shared by the command-line tools (argument parsing only; no algorithm lives here)."""

from __future__ import annotations

import ast
from typing import Any


def parse_key_values(pairs: list[str], flag: str) -> dict[str, Any]:
    """``["key=value", ...]`` -> a dict, each value read as a Python literal (kept as a string when it is not
    one); a malformed pair raises ValueError naming ``flag`` and the pair."""
    out: dict[str, Any] = {}
    for pair in pairs:
        key, sep, raw = pair.partition("=")
        if not sep or not key:
            raise ValueError(f"{flag} {pair!r} must look like key=value")
        try:
            out[key] = ast.literal_eval(raw)
        except (ValueError, SyntaxError):
            out[key] = raw
    return out

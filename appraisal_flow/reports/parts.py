"""A generated part of a hand-written page, between its two markers.

``sweep-report --markdown`` writes a sweep's tables into a reproduction page, and Figure 3's
claims beside them; the text around the parts is written by hand and never touched."""

from __future__ import annotations

from pathlib import Path


def write_part(page: Path, begin: str, end: str, part: str, after: str | None = None) -> None:
    """Put ``part`` in ``page`` in place of what lies from ``begin`` to ``end``; when the page
    has no such part, just after the marker ``after`` (if it is there), else at the end (the
    page is made when missing)."""
    text = page.read_text(encoding="utf-8") if page.is_file() else ""
    if begin in text and end in text:
        head, rest = text.split(begin, 1)
        text = head + part + rest.split(end, 1)[1]
    elif after is not None and after in text:
        head, rest = text.split(after, 1)
        text = head + after + "\n\n" + part + rest
    else:
        text = text + ("\n" if text else "") + part + "\n"
    page.write_text(text, encoding="utf-8")

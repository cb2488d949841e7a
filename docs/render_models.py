"""Write docs/models.md: every bundled graph, described and drawn (Mermaid), from graphs/.

    python docs/render_models.py          # rewrite docs/models.md
    python docs/render_models.py --check  # exit 1 if docs/models.md is out of date
"""

from __future__ import annotations

import sys
from pathlib import Path

from appraisal_flow.core.spec import load_graph
from appraisal_flow.core.validate import validate
from appraisal_flow.data import bundled_names
from appraisal_flow.render import to_mermaid

TARGET = Path(__file__).resolve().parent / "models.md"


def models_page() -> str:
    parts = [
        "# The bundled models\n",
        "Generated from `graphs/` by `python docs/render_models.py`; dashed edges are delayed.\n",
    ]
    for name, path in bundled_names("graphs").items():
        spec = load_graph(path)
        parts.append(f"## `{name}`\n")
        parts.append(f"`graphs/{path.name}`: {spec.description.strip()}\n")
        parts.append(f"```mermaid\n{to_mermaid(validate(spec))}```\n")
    return "\n".join(parts)


if __name__ == "__main__":
    page = models_page()
    if "--check" in sys.argv:
        sys.exit(0 if TARGET.read_text(encoding="utf-8") == page else 1)
    TARGET.write_text(page, encoding="utf-8")

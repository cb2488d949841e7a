"""The docs pages made from the code, at every build (docs/hooks.py adds them to the site).

- ``models.md``: every bundled graph with its description, its drawing (Mermaid) and YAML;
- ``blocks.md``: every registered block with its ports (types, ranges, named fields), its
  declared state, its params (defaults, bounds) and its docstring;
- a page per repository file the docs link to (``graphs/exp1_reflex_association.yaml``),
  so those links work on the site too.

Made from the registry and graphs/ as they are, so they cannot go stale.
"""

from __future__ import annotations

import inspect
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
LANGUAGES = {".yaml": "yaml", ".yml": "yaml", ".py": "python", ".json": "json", ".toml": "toml"}


# diagrams drawn at their natural size (labels as Mermaid sets them, 16 px), scrolling in
# the column when wider than it, rather than shrunk to fit it
SMALL = 6  # blocks a graph may have and still be drawn whole on the models page
NATURAL_SIZE = '%%{init: {"flowchart": {"useMaxWidth": false}}}%%\n'


def models_page() -> str:
    """Each bundled graph: its overview (one node per part), a diagram per part with its
    blocks linked to the block reference, a link to the whole graph at full size, its YAML."""
    parts = [
        "# The bundled models\n",
        "Every graph in `graphs/`, drawn from the graph as it is (dashed edges are delayed). "
        "A graph of several parts (its subgraphs, and its other blocks by family: the SEC "
        "sequences, the state stores, the schematic level, the goals) is drawn as an overview, "
        "one node per part, then part by part; each block links to its entry in the "
        "[block reference](blocks.md), and the whole graph is on a page of its own at full "
        "size. `appraisal-flow render NAME --overview` and `--part PART` draw the same views "
        "for a paper. Run one by its name: `appraisal-flow run exp1`.\n",
    ]
    for name, spec, graph, source in _bundled():
        parts.append(f"## `{name}`\n")
        parts.append(f"[`{source}`](repo/{source}.md): {spec.description.strip()}\n")
        parts.append(f"[The whole graph at full size](models/{name}.md).\n")
        parts.append(_views(graph))
        yaml_text = (ROOT / source).read_text(encoding="utf-8").rstrip()
        parts.append(f'??? note "{source}"\n\n    ```yaml\n{_indent(yaml_text)}\n    ```\n')
    return "\n".join(parts)


def model_pages() -> dict[str, str]:
    """``models/<name>.md`` for each bundled graph: the whole graph at its natural size."""
    from appraisal_flow.render import to_mermaid

    return {
        name: f"# `{name}`, the whole graph\n\n{spec.description.strip()}\n\n"
        "Drawn at full size: scroll to pan. Part by part, with links to the blocks: "
        f"[the models page](../models.md#{name.replace('_', '-')}).\n\n"
        f"```mermaid\n{NATURAL_SIZE}{to_mermaid(graph)}```\n"
        for name, spec, graph, _ in _bundled()
    }


def _bundled():
    from appraisal_flow.core.files import bundled_names
    from appraisal_flow.core.spec import load_graph
    from appraisal_flow.core.validate import validate

    for name, path in bundled_names("graphs").items():
        spec = load_graph(path)
        source = path.relative_to(ROOT) if path.is_relative_to(ROOT) else Path("graphs", path.name)
        yield name, spec, validate(spec, structure_only=True), source  # optional extras or not


def _views(graph) -> str:
    """The overview and one diagram per part (one diagram for a small graph or one of one
    part), each diagram's blocks listed with links to the block reference."""
    from appraisal_flow.core.block import registered_blocks
    from appraisal_flow.render import parts, render, to_mermaid

    found = parts(graph)
    known = registered_blocks()

    def links(names: list[str]) -> str:
        items = []
        for block in names:
            kind = graph.blocks[block].type_name
            target = f"[`{kind}`](blocks.md#{kind})" if kind in known else f"`{kind}`"
            items.append(f"`{block}` ({target})")
        return "Blocks: " + ", ".join(items) + ".\n"

    if len(found) == 1 or len(graph.blocks) <= SMALL:
        names = [n for ns in found.values() for n in ns]
        return f"```mermaid\n{NATURAL_SIZE}{to_mermaid(graph)}```\n\n{links(names)}"
    out = [
        f"**Overview**\n\n```mermaid\n{NATURAL_SIZE}{render(graph, 'mermaid', overview=True)}```\n"
    ]
    for part, names in found.items():
        drawing = render(graph, "mermaid", part=part)
        out.append(f"**Part `{part}`**\n\n```mermaid\n{NATURAL_SIZE}{drawing}```\n\n{links(names)}")
    return "\n".join(out)


def blocks_page() -> str:
    from appraisal_flow.cli import _describe
    from appraisal_flow.core.block import registered_blocks

    blocks = registered_blocks()
    parts = [
        "# Block reference\n",
        f"The {len(blocks)} registered blocks, generated from the registry at build time "
        "(`appraisal-flow blocks --json` gives the same as data). A port's type reads "
        "`kind[length: named entries] in [low, high]`; `*` is a length taken from the "
        "producer, `any` one fixed by the params.\n",
    ]
    families: dict[str, list[str]] = {}
    for name, cls in blocks.items():
        families.setdefault(cls.__module__, []).append(name)
    for module, names in families.items():
        parts.append(f"## `{module}`\n")
        about = inspect.getdoc(sys.modules[module]) or ""
        if about:  # the family's own account: what of the paper it builds
            parts.append(about + "\n")
        for name in names:
            parts.append(_block(_describe(name, blocks[name]), blocks[name]))
    return "\n".join(parts)


PORT_LINE = re.compile(r"^(in|out)\s+([\w, ]+?):\s+(\S.*)$")


def port_notes(doc: str) -> tuple[dict[str, str], str]:
    """A block docstring's port lines (``in  ir: float[8]   the IR readings``) as each port's
    description, and the docstring without them. The port's type is not taken from the
    docstring: the table shows the one the code declares, so the two cannot disagree."""
    notes: dict[str, str] = {}
    kept: list[str] = []
    last: list[str] = []
    for line in doc.splitlines():
        found = PORT_LINE.match(line.strip())
        if found:
            _, names, rest = found.groups()
            text = re.split(r"\s{2,}", rest, maxsplit=1)
            last = [n.strip() for n in names.split(",")]
            for n in last:
                notes[n] = text[1] if len(text) > 1 else ""
        elif last and line.startswith(" ") and line.strip():  # a port line going on
            for n in last:
                notes[n] = f"{notes[n]} {line.strip()}".strip()
        else:
            last = []
            kept.append(line)
    return notes, "\n".join(kept).strip()


def bounds_text(bounds: str) -> str:
    """A param's bounds in the ports' form (``in [low, high]``, an open end inf): ``ge 1
    le 390625`` -> ``[1, 390,625]``, ``gt 0`` -> ``(0, inf]``."""
    words = bounds.split()
    limits = dict(zip(words[::2], words[1::2]))
    if not limits:
        return ""

    def number(text: str) -> str:
        value = float(text)
        return f"{value:,.0f}" if value.is_integer() else f"{value:g}"

    low = (
        f"[{number(limits['ge'])}"
        if "ge" in limits
        else (f"({number(limits['gt'])}" if "gt" in limits else "[-inf")
    )
    high = (
        f"{number(limits['le'])}]"
        if "le" in limits
        else (f"{number(limits['lt'])})" if "lt" in limits else "inf]")
    )
    return f"{low}, {high}"


def _block(entry: dict, cls: type) -> str:
    lines = [f"### `{entry['name']}`\n", f"`{entry['class']}`"]
    lines.append("")
    notes, doc = port_notes(inspect.cleandoc(cls.__doc__ or ""))
    if doc:
        summary, _, rest = doc.partition("\n")
        lines.append(summary + "\n")
        if rest.strip():
            lines.append(rest.strip() + "\n")
    rows = [
        ("in", p["name"], p["type"], notes.get(p["name"], "") + ("" if p["required"] else
         " (optional)")) for p in entry["inputs"]
    ]  # fmt: skip
    rows += [("out", p["name"], p["type"], notes.get(p["name"], "")) for p in entry["outputs"]]
    rows += [("state", s["name"], s["type"], s["doc"]) for s in entry["state"]]
    if rows:
        lines.append("| | port | type | what it is |\n|---|---|---|---|")
        lines += [f"| {a} | `{b}` | `{c}` | {_cell(d.strip())} |" for a, b, c, d in rows]
        lines.append("")
    if entry["params"]:
        lines.append("| param | type | default | range | what it sets |\n|---|---|---|---|---|")
        for p in entry["params"]:
            default = "required" if p["required"] else f"`{p['default']!r}`"
            lines.append(
                f"| `{p['name']}` | {_cell(p['type'])} | {_cell(default)} "
                f"| {bounds_text(p['bounds'])} | {_cell(p['doc'])} |"
            )
        lines.append("")
    return "\n".join(lines)


def repo_page(path: str) -> str:
    """A repository file shown on the site: its path and its text."""
    text = (ROOT / path).read_text(encoding="utf-8").rstrip()
    language = LANGUAGES.get(Path(path).suffix, "text")
    return f"# `{path}`\n\nThe file as it is in the repository.\n\n```{language}\n{text}\n```\n"


def _indent(text: str) -> str:
    return "\n".join(("    " + line) if line else "" for line in text.splitlines())


def _cell(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")

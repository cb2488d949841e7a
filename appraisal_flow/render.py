"""Draw a graph for papers and docs: Mermaid, DOT, or SVG through graphviz's ``dot``."""

from __future__ import annotations

import shutil
import subprocess

from appraisal_flow.core.errors import UserError
from appraisal_flow.core.validate import Graph


def _id(name: str) -> str:
    return name.replace(".", "__")


def _groups(graph: Graph) -> dict[str, list[str]]:
    """Blocks by the subgraph they came from (the prefix of a dotted name)."""
    groups: dict[str, list[str]] = {}
    for name in graph.spec.blocks:
        groups.setdefault(name.rpartition(".")[0], []).append(name)
    return groups


def _label(graph: Graph, name: str) -> str:
    return f"{name.rpartition('.')[2]}\\n({graph.blocks[name].type_name.rpartition(':')[2]})"


def to_mermaid(graph: Graph) -> str:
    lines = ["flowchart LR"]
    for group, names in _groups(graph).items():
        indent = "  "
        if group:
            lines.append(f"  subgraph {_id(group)}[{group}]")
            indent = "    "
        for name in names:
            label = _label(graph, name).replace("\\n", "<br/>")
            lines.append(f'{indent}{_id(name)}["{label}"]')
        if group:
            lines.append("  end")
    for c in graph.spec.connections:
        text = f"{c.src_port} → {c.dst_port}" + (f" (delay {c.delay})" if c.delay else "")
        arrow = "-.->" if c.delay else "-->"
        lines.append(f'  {_id(c.src)} {arrow}|"{text}"| {_id(c.dst)}')
    return "\n".join(lines) + "\n"


def to_dot(graph: Graph) -> str:
    lines = [f'digraph "{graph.spec.name}" {{', "  rankdir=LR;", "  node [shape=box, fontsize=10];"]
    for group, names in _groups(graph).items():
        indent = "  "
        if group:
            lines += [f'  subgraph "cluster_{_id(group)}" {{', f'    label="{group}";']
            indent = "    "
        for name in names:
            lines.append(f'{indent}"{name}" [label="{_label(graph, name)}"];')
        if group:
            lines.append("  }")
    for c in graph.spec.connections:
        style = ", style=dashed" if c.delay else ""
        label = f"{c.src_port}→{c.dst_port}" + (f" (z^-{c.delay})" if c.delay else "")
        lines.append(f'  "{c.src}" -> "{c.dst}" [label="{label}", fontsize=8{style}];')
    lines.append("}")
    return "\n".join(lines) + "\n"


def to_svg(graph: Graph) -> str:
    dot = shutil.which("dot")
    if dot is None:
        raise UserError(
            "svg needs the graphviz 'dot' program, which is not installed "
            "(Debian/Ubuntu: apt-get install graphviz); --format dot or mermaid need nothing"
        )
    result = subprocess.run([dot, "-Tsvg"], input=to_dot(graph), capture_output=True, text=True)
    if result.returncode != 0:
        raise RuntimeError(f"dot failed: {result.stderr.strip()}")
    return result.stdout


RENDERERS = {"mermaid": to_mermaid, "dot": to_dot, "svg": to_svg}

"""What a derived graph (``extends``) does with its base's metrics, and finding its base by
a bundled graph's name."""

from pathlib import Path

import pytest

from appraisal_flow.core.assembly import assemble
from appraisal_flow.core.errors import UserError
from appraisal_flow.core.spec import load_graph
from appraisal_flow.core.validate import validate
from appraisal_flow.reports.metric_checks import check_run_metrics
from tests.support import cli

ROOT = Path(__file__).resolve().parents[2]
EXP1 = ROOT / "graphs" / "exp1_reflex_association.yaml"
WITHOUT_LEARNING = f"""\
extends: {EXP1}
blocks:
  quantizer: null
  reflex: null
  matrix: null
  selector: null
  contradictions: null
  vehicle: {{type: braitenberg}}
connections:
  - env.ir -> vehicle.ir
  - vehicle.left -> env.left
  - vehicle.right -> env.right
"""


def metrics_of(path: Path) -> dict:
    """The graph's metrics as run checks them, against the simulator's own columns."""
    run = assemble(path)
    env = run.open()
    try:
        return check_run_metrics(run.spec, run.graph, env)
    finally:
        env.close()


def test_a_derived_graph_drops_inherited_columns_and_plots_with_null(tmp_path):
    graph = tmp_path / "derived.yaml"
    graph.write_text(
        WITHOUT_LEARNING + "metrics:\n"
        "  columns: {reflex_share: null, learned_share: null, default_share: null,"
        " associations: null, contradictions: null}\n"
        "  plots: {behaviour: null}\n"
        "  summary: [hit_onsets]\n"
    )
    metrics = metrics_of(graph)
    assert "reflex_share" not in metrics["columns"] and "hit_onsets" in metrics["columns"]
    assert list(metrics["plots"]) == ["hits"]


def test_an_inherited_column_naming_a_removed_block_is_an_error_at_the_derived_file(tmp_path):
    graph = tmp_path / "derived.yaml"
    graph.write_text(WITHOUT_LEARNING)
    with pytest.raises(UserError) as caught:
        metrics_of(graph)
    lines = [str(p) for p in caught.value.problems]
    assert all(line.startswith(f"{graph}:1:") for line in lines), lines
    assert any(
        "'reflex_share': no port or supervisor column 'selector.source'" in line
        and f"inherited from {EXP1}:" in line
        for line in lines
    ), lines


def test_dropping_a_column_the_base_lacks_is_an_error_at_its_line(tmp_path):
    graph = tmp_path / "derived.yaml"
    graph.write_text(f"extends: {EXP1}\nmetrics:\n  columns:\n    nothing_like_it: null\n")
    result = cli("validate", graph)
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert f"{graph}:4:5: metrics.columns: 'nothing_like_it: null' drops" in result.stderr


def test_a_graph_extends_a_bundled_graph_by_its_name(tmp_path):
    graph = tmp_path / "slow.yaml"
    graph.write_text("extends: braitenberg\nblocks:\n  vehicle: {params: {forward_speed: 4}}\n")
    spec = load_graph(graph)
    assert spec.blocks["vehicle"].params["forward_speed"] == 4 and spec.world == "arena"
    validate(spec)


def test_a_misspelt_bundled_base_is_an_error_that_names_the_nearest(tmp_path):
    graph = tmp_path / "slow.yaml"
    graph.write_text("extends: braitenbreg\n")
    result = cli("validate", graph)
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert f"{graph}:1:10: no graph file or bundled graph 'braitenbreg'" in result.stderr
    assert "did you mean 'braitenberg'" in result.stderr

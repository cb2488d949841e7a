# replaces: graphs/sweeps/exp2.yaml
# found: a sweep file's world naming no world (world: exp2) was reported at the command
# line, with no FILE:LINE:COL, when the sweep checked its worlds before running
graph: exp2
world: exp2
steps: 40000
seeds: 0-9
reference: exp2-no-schemes
variants:
  - name: exp2
  - name: exp2-no-schemes
    graph: exp2-no-schemes

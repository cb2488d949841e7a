# The paper's Figure 3 study in the first model's older world, the arena (a 1 m walled
# square with inner walls, a corner, a box and posts): the first model at threshold 50,
# ten seeds of one million steps. exp1's own world is the city (sweeps/fig3); this is the
# second world. Run it with
#   appraisal-flow sweep sweeps/fig3_arena --out sweeps/fig3_arena
#   appraisal-flow sweep-report sweeps/fig3_arena --markdown docs/reproduction/exp1.md
graph: exp1
description: Figure 3, first model at threshold 50 over 10 seeds, in the arena
world: arena
steps: 1000000
seeds: 0-9
variants:
  - name: threshold=50
    set: {matrix.threshold: 50}
claims:
  changepoint: piecewise-constant
  penalty: 3.0

# The paper's Figure 3: the first model (reflex and association) at threshold 50, in the
# paper's city for it (city_no_plates: the city's buildings, river and green spaces; its
# plates are the second experiment's), ten seeds of one million steps (8.9 simulated hours
# each). Run it with
#   appraisal-flow sweep sweeps/fig3 --out sweeps/fig3
#   appraisal-flow sweep-report sweeps/fig3 --markdown docs/reproduction/exp1.md
# and read sweeps/fig3/plots/hit_onsets.png: hits per window, mean and band over seeds; the
# page's claims table measures Figure 3's three claims per seed (the claims section below).
graph: exp1                 # graphs/exp1_reflex_association.yaml, on city_no_plates
description: Figure 3, first model at threshold 50 over 10 seeds, in the city
steps: 1000000
seeds: 0-9
variants:
  # the matrix's threshold: associations above it drive the wheels, and are counted
  - name: threshold=50
    set: {matrix.threshold: 50}
claims:
  changepoint: piecewise-constant   # plateaux: constant segments, least squares, a penalty
  penalty: 3.0                      # per change, times the noise variance and log(windows)

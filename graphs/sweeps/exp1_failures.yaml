# The failures the paper predicts for the first model, each with the signal it blames, in
# the paper's city: a too strong signal (exp1-strong-signal: one hit step writes a whole
# association: "the robot spins round"), a non-uniform signal (exp1-nonuniform-signal: only
# the left half of the front sensors signals a hit: "the robot follows the walls") and no
# signal (exp1-no-signal: the bundled city with its plates, below the IR rays: "unable to
# detect a small obstacle close to its wheels"), beside exp1 (city_no_plates). Each variant
# runs in its graph's world. 4 seeds of 300,000 steps (2.7 simulated hours): the pinning on
# a plate comes within 200,000 steps. Run it with
#   appraisal-flow sweep sweeps/exp1_failures --out sweeps/exp1_failures
#   appraisal-flow sweep-report sweeps/exp1_failures --markdown docs/reproduction/exp1.md --golden-steps 10000
graph: exp1
description: exp1's predicted failures, each with the signal the paper blames, in the city
steps: 300000
seeds: 0-3
reference: exp1
variants:
  - name: exp1
  - name: strong-signal          # increment 60: one hit step writes a learned association
    graph: exp1-strong-signal
  - name: nonuniform-signal      # only sensors 0-2 (the left half) signal a hit
    graph: exp1-nonuniform-signal
  - name: no-signal              # the bundled city, with its plates below the IR rays
    graph: exp1-no-signal
claims:
  changepoint: piecewise-constant
  penalty: 3.0

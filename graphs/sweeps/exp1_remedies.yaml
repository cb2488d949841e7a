# The first model, in the paper's city (city_no_plates), beside the paper's cognitive and
# affective remedies, over 10 seeds of 80,000 steps (43 simulated minutes each): the
# cognitive one (exp1-art, a Fuzzy ART
# network making the sensor categories), the affective one (exp1-graded, a signal graded
# by how hard the hit is: how far the reading passed the hit threshold) and the affective
# one graded by an appraisal (exp1-appraised: the displeasure of the approach, the novelty
# of the nearest front reading). 80,000 steps, not the 1,000,000 of fig3, so the 40
# members run in under 20 minutes on 2 cores: the start of the learning curve, enough to
# compare how fast each learns, not where each ends. exp1_remedies_arena is the same study
# in the arena. Run it with
#   appraisal-flow sweep sweeps/exp1_remedies --out sweeps/exp1_remedies
#   appraisal-flow sweep-report sweeps/exp1_remedies --markdown docs/reproduction/exp1.md --golden-steps 10000
graph: exp1
description: exp1 against its cognitive and affective remedies over 10 seeds, in the city
steps: 80000
seeds: 0-9
reference: exp1
variants:
  - name: exp1
  - name: exp1-art               # Fuzzy ART categories in place of the 5^6 grid
    graph: exp1-art
  - name: exp1-graded            # each hit step adds how far the reading passed the threshold
    graph: exp1-graded
  - name: exp1-appraised         # each hit step adds the approach's displeasure (its novelty)
    graph: exp1-appraised

# Scherer's stimulus evaluation checks as one subgraph: novelty -> pleasantness -> goal
# significance -> coping, each a block vectorised over the emotional processes (the length
# of `stimulus`). A graph includes the whole sequence in one line:
#   appraisal: {include: parts/sec.yaml}
# and connects to `appraisal.stimulus` and from `appraisal.significance` (and, for goal
# significance to gate by what the goal needs free, `appraisal.side` and
# `appraisal.expected`: each process's side and the goal's expected body); the second model
# includes it twice (the first appraisal over the sensors, the second over changes of the
# internal state). Override an inner param with params: {novelty: {depth: 32}} or
# --set appraisal.novelty.depth=32.
name: sec
description: the four stimulus evaluation checks, one subgraph
dt: 0.032
blocks:
  novelty:      {type: novelty, params: {depth: 64}}
  pleasantness: {type: pleasantness}
  significance: {type: goal_significance, params: {goals: 5}}
  coping:       {type: coping, params: {threshold: 10}}
connections:
  - novelty.novelty -> pleasantness.novelty
  - pleasantness.pleasantness -> significance.pleasantness
  - significance.significance -> coping.significance
  - pleasantness.pleasantness -> coping.pleasantness
inputs:
  stimulus: [novelty.stimulus]
  threshold: [novelty.threshold]
  memory: [novelty.memory]
  tendency: [pleasantness.tendency]
  goal: [significance.goal]
  side: [significance.side]
  expected: [significance.expected]
outputs:
  novelty: novelty.novelty
  pleasantness: pleasantness.pleasantness
  significance: significance.significance
  coping: coping.coping

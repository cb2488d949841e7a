# replaces: graphs/parts/sec.yaml
# found: an exposed input named by a number (1:) made include a TypeError (str + int)
name: sec
blocks:
  novelty:      {type: novelty, params: {depth: 16}}
  pleasantness: {type: pleasantness}
  significance: {type: goal_significance, params: {goals: 5}}
  coping:       {type: coping, params: {threshold: 10}}
connections:
  - novelty.novelty -> pleasantness.novelty
  - pleasantness.pleasantness -> significance.pleasantness
  - significance.significance -> coping.significance
  - pleasantness.pleasantness -> coping.pleasantness
inputs:
  1: [novelty.stimulus]
  threshold: [novelty.threshold]
  tendency: [pleasantness.tendency]
  goal: [significance.goal]
outputs:
  novelty: novelty.novelty
  pleasantness: pleasantness.pleasantness
  2: significance.significance
  coping: coping.coping

name: exp1-appraised
description: >-
  The affective remedy graded by an appraisal: each hit step adds the displeasure the
  approach gives, Scherer's novelty check on the nearest front reading against the last
  few (an obstacle that came near suddenly displeases more than one met slowly), scaled,
  in place of a constant 1. A hit step that brings nothing newly near adds nothing.
extends: exp1_reflex_association.yaml
blocks:
  # one emotional process: how near the nearest of the front sensors reads, in [0, 1]; its
  # tendency -1 makes an increase displeasing, so its positive novelty is the displeasure
  processes:
    type: emotional_processes
    params:
      processes:
        - {name: near, source: ir, sensors: [front], tendency: -1, threshold: 0.02, memory: 8}
  novelty:     {type: novelty, params: {depth: 8}}
  displeasure: {type: largest, params: {floor: 0.0}}   # the approach's novelty, never < 0
  # k 20: over the first 50,000 steps of seed 0 it learns as many associations as exp1 (20
  # and 19), so it differs from exp1 in where its reinforcement goes, not in how much
  scale:       {type: gain, params: {k: 20.0}}
  matrix:      {params: {dtype: float32}}
connections:
  - env.ir -> processes.ir
  - processes.stimulus -> novelty.stimulus
  - processes.threshold -> novelty.threshold
  - processes.memory -> novelty.memory
  - novelty.novelty -> displeasure.in
  - displeasure.out -> scale.in
  - scale.out -> matrix.amount

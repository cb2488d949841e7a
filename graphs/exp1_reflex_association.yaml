name: exp1
description: >-
  The paper's first model: a reflex turns away from hits, an association matrix learns
  (previous sensor configuration -> reflex motor configuration) on every hit step, and
  learned associations above the threshold drive the wheels before a hit happens.
  Rows of docs/design.md's table of differences: the world, three plateaux, side
  before front, the tail, the open choices.
dt: 0.032
# the paper's first experiment runs in its city ("a city with buildings, a river, and green
# spaces"); its plates are the second experiment's, so exp1 runs in the city without them
world: city_no_plates
blocks:
  # sensors by the robot file's groups: front is its six front sensors, left to right
  quantizer: {type: ir_quantizer, params: {levels: 5, sensors: [front]}}
  hits:      {type: hit_detector, params: {threshold: 900}}
  reflex:    {type: reflex, params: {front_turn_steps: 18, side_turn_steps: 1, hold_steps: 3}}
  # the paper's threshold of 50, in one place: the matrix says when an association is
  # learned enough to act on (best_learned, which the selector follows) and counts them
  matrix:    {type: association_matrix, params: {dtype: uint16, increment: 1, threshold: 50}}
  selector:  {type: behaviour_selector, params: {forward_speed: 10}}
  # a measure, not part of the model: reinforcements the next ones contradict (another
  # turn taught for the same sensor configuration within 10,000 steps)
  contradictions: {type: contradictions, params: {window: 10000}}
# what the association matrix learned from, step by step: the Figure 3 report replays the
# matrix from these (appraisal_flow/reports/figure3.py) to count learned rows by hit side
record: [quantizer.config, reflex.config]
connections:
  - env.ir -> quantizer.ir
  - env.ir -> hits.ir
  - env.ir -> reflex.ir
  - hits.hit -> reflex.hit
  - hits.onset -> reflex.onset
  - hits.side -> reflex.side
  - {from: quantizer.config, to: matrix.config, delay: 1}   # the PREVIOUS sensor configuration
  - quantizer.config -> matrix.current
  - reflex.config -> matrix.motor
  - hits.hit -> matrix.learn                                # the signal: every hit step
  - reflex.active -> selector.hit                           # the reflex's hold steps drive too
  - reflex.config -> selector.reflex_config
  - matrix.best_motor -> selector.best_motor
  - matrix.best_learned -> selector.best_learned
  - {from: quantizer.config, to: contradictions.config, delay: 1}
  - reflex.config -> contradictions.motor
  - hits.hit -> contradictions.learn
  - selector.left -> env.left
  - selector.right -> env.right
metrics:
  window: 10000
  columns:
    hit_onsets:      {of: hits.onset, agg: sum}
    hit_steps:       {of: hits.hit, agg: sum}
    hits_left:       {of: hits.side, agg: count, value: 1, when: hits.onset}
    hits_front:      {of: hits.side, agg: count, value: 0, when: hits.onset}
    hits_right:      {of: hits.side, agg: count, value: -1, when: hits.onset}
    reflex_share:    {of: selector.source, agg: share, value: 0}
    learned_share:   {of: selector.source, agg: share, value: 1}
    default_share:   {of: selector.source, agg: share, value: 2}
    associations:    {of: matrix.learned, agg: last}
    contradictions:  {of: contradictions.contradicted, agg: sum}
    # the paper's "no signal": touching something while no IR sensor reads a hit
    unseen_contacts: {of: supervisor.contact_onset, agg: sum, unless: hits.hit}
  plots:
    hits:
      columns: [hit_onsets, hits_left, hits_front, hits_right]
      title: Hits per window (the paper's Figure 3)
      ylabel: hit onsets per window
    behaviour:
      columns: [reflex_share, learned_share, default_share]
      title: What drives the wheels
      ylabel: share of steps
  summary: [hit_onsets, contacts, associations]

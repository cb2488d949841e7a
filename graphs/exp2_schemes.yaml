name: exp2
description: >-
  The paper's second model whole, as the paper writes it: exp2-no-schemes plus the
  schematic level and the conceptual level. Each time the internal state turns strongly
  displeased a tentative scheme takes the newest stimulus (the colours that had just become
  visible, and where in the camera's row they were); if the goal then in focus brings the
  state back to normal soon, the scheme is kept with the body representation of the
  moment. Whenever its colours are seen again it writes that pattern into the body
  representation, on the side where the colours are now (an "illusion" of the object), so
  the robot turns away from a river, a park or a plate before it gets there. The
  conceptual level runs the same appraisal sequence over changes of the internal state;
  its coping changes goal focus and the state. Rows of docs/design.md's table of
  differences: schemes learn from strong displeasure, a scheme's pattern, a scheme kept,
  the body a scheme keeps, position, illusions held, fading, the ground, merging, capacity,
  the second sequence, control schemes.
# The paper's per-step algorithm, line by line, and the blocks that do it in this graph:
#   do first appraisal sequence (-> check sensors)   processes -> appraisal (parts/sec.yaml)
#   change body representation                       appraisal -> body
#   change state                                     appraisal -> state
#   do schematic process (-> check each scheme)      schemes (matching the colours now,
#                                                    placed where they are seen)
#   change body representation                       schemes.pattern -> body.schemes
#   change state                                     (schemes change no state: the illusion
#                                                    acts through the body)
#   do second appraisal sequence (-> changes in state)   conceptual (parts/sec.yaml again)
#   change goal focus                                conceptual.coping -> focus.conceptual
#   change state                                     conceptual.coping -> state.second_coping
#   do learning rule                                 schemes (learning)
#   do cognitive process                             focus -> decision -> motors
# The second sequence checks the changes of the state as the last step left it
# (state.state -> conceptual.stimulus, delay 1), so its coping reaches goal focus and joins
# the state's means in the same step (one more emotional process: internal_state's
# second_* inputs). Only its coping is fed back: fed back whole, the second sequence's
# pleasantness (the state's pleasantness falling displeases) lowers the state's
# pleasantness further, a loop that makes strong displeasure recur and keeps a scheme of
# the floor alive (2 seeds, city: 3 % of the free floor covered). Matching must come before
# the body representation in a step, learning after the internal state and the goal; one
# block does both, so its learning reads the previous step's body, goal and state events
# (delay 1): the learning rule runs one step late.
# exp2-tuned is the model this graph was before it followed the paper in these points
# (only the danger and movement processes teach, illusions as learned, the second sequence
# reaching goal focus alone, no urgency in goal decision).
extends: exp2_appraisal.yaml
blocks:
  colour_novelty: {type: novelty, params: {depth: 64}}   # what changed in the colours
  schemes:
    type: schemes
    # learns on every strong displeasure, from the newest novelty of the last 100 steps,
    # with the body representation at that moment. It is kept if within 150 steps the
    # state is normal again and its colours are out of view (the goal took the robot away
    # from them: a colour still in view was not what displeased). A match writes its
    # illusion on the side where its colours are now (ahead: as it was learned); an
    # illusion lasts 8 steps (a quarter of a second) after its colours leave the camera's
    # view, so the turn it starts takes the robot's side clear of the object too. A scheme
    # that matched more than half of the last 1,000 steps (32 s) is of the ground, not of
    # an object, and goes.
    params: {source: novelty, acts_on: body, match: 0.6, window: 150, recent: 100, capacity: 50,
             hold: 8, body_of: displeasure, kept_when: gone, ground: 0.5, ground_window: 1000}
  conceptual: {include: parts/sec.yaml}
  # the conceptual level's tendencies per internal-state field (novelty, pleasantness,
  # significance, coping): pleasantness and coping rising please, the others are neutral
  conceptual_tendency: {type: constant, params: {value: [0, 1, 0, 1]}}
connections:
  - colour.density -> colour_novelty.stimulus
  - colour.density -> schemes.features
  - colour_novelty.novelty -> schemes.novelty
  - {from: body.pattern, to: schemes.body, delay: 1}
  - {from: focus.goal, to: schemes.goal, delay: 1}
  - {from: state.strong_displeasure, to: schemes.displeasure, delay: 1}
  - {from: state.normal, to: schemes.normal, delay: 1}
  - colour.position -> schemes.position
  - schemes.pattern -> body.schemes
  - {from: state.state, to: conceptual.stimulus, delay: 1}
  - conceptual_tendency.out -> conceptual.tendency
  - {from: focus.goal, to: conceptual.goal, delay: 1}
  - conceptual.coping -> focus.conceptual
  - conceptual.coping -> state.second_coping
record: [schemes.pattern, schemes.matched, schemes.created, schemes.kept, schemes.destroyed,
         schemes.where]
metrics:
  columns:
    schemes_created:   {of: schemes.created, agg: sum}
    schemes_kept:      {of: schemes.kept, agg: sum}
    schemes_destroyed: {of: schemes.destroyed, agg: sum}
    schemes_extinct:   {of: schemes.extinct, agg: sum}
    schemes:           {of: schemes.count, agg: last}
    illusion_steps:    {of: schemes.matched, agg: sum}
  plots:
    schemes:
      columns: [schemes_created, schemes_kept, schemes_destroyed, schemes_extinct, schemes]
      title: Schemes created, kept, destroyed, extinct, and held
      ylabel: "per window (held: at its end)"
    inner:    # part 1's timeline, with the schematic level's events
      kind: timeline
      series: [state.state, body.pattern, schemes.pattern, focus.goal]
      events:
        - {of: supervisor.contact_onset, label: contact}
        - {of: supervisor.zone_entry, label: zone entry}
        - {of: state.strong_displeasure, label: strong displeasure}
        - {of: schemes.created, label: scheme created}
        - {of: schemes.kept, label: scheme kept}
        - {of: schemes.destroyed, label: scheme destroyed}
      last: 3000
      title: "The last 3,000 steps: internal state, body representation, illusions, goal"
    goal_path:
      kind: trajectory
      color: focus.goal
      events:
        - {of: supervisor.contact_onset, label: contact}
        - {of: supervisor.zone_entry, label: zone entry}
        - {of: schemes.matched, label: scheme-driven avoidance}
        - {of: schemes.created, label: scheme created}
      last: 20000
      title: The path by the goal in focus, where schemes matched
  summary: [danger_entries, contacts_plate, free_cells_visited, cells_visited, stuck_steps, goal_switches, hit_onsets, obstacles_near, schemes]

name: exp2
description: >-
  The paper's second model whole: exp2-no-schemes plus the schematic level, where schemes
  learned from strong displeasure (the colours that had just become visible, paired with
  the body representation at the time and the goal that brought the state back to
  normal) write an "illusion" into the body representation whenever those colours are
  seen again, so the robot turns away from a river, a park or a plate before it gets
  there; and the conceptual level, the same
  appraisal sequence run a second time over changes of the internal state, whose coping
  feeds goal focus.
# The paper's per-step algorithm, line by line, and the blocks that do it in this graph:
#   do first appraisal sequence (-> check sensors)   processes -> appraisal (parts/sec.yaml)
#   change body representation                       appraisal -> body
#   change state                                     appraisal -> state
#   do schematic process (-> check each scheme)      schemes (matching the colours now)
#   change body representation                       schemes.pattern -> body.schemes
#   change state                                     (schemes change no state: the illusion
#                                                    acts through the body)
#   do second appraisal sequence (-> changes in state)   conceptual (parts/sec.yaml again)
#   change goal focus                                conceptual.coping -> focus.conceptual
#   change state                                     (exp2-conceptual-state: conceptual.coping
#                                                    -> state.second_coping; see below)
#   do learning rule                                 schemes (learning)
#   do cognitive process                             focus -> decision -> motors
# The second sequence checks the changes of the state as the last step left it
# (state.state -> conceptual.stimulus, delay 1), so its coping reaches goal focus in the
# same step. That it also changes the internal state, as the algorithm has it, is the
# variant exp2-conceptual-state (its coping joins the state's means): not kept here, as it
# lowered coverage in town (docs/reproduction/exp2.md, "What the paper's checks changed").
# Fed back whole, the second sequence's pleasantness (the state's pleasantness falling
# displeases) lowers the state's pleasantness further, a loop that makes strong
# displeasure recur and keeps a scheme of the floor alive (2 seeds, city: 3 % of the free
# floor covered). Matching must come before the body representation in a
# step, learning after the internal state and the goal; one block does both, so its
# learning reads the previous step's body, goal and state events (delay 1): the learning
# rule runs one step late.
extends: exp2_appraisal.yaml
blocks:
  colour_novelty: {type: novelty, params: {depth: 64}}   # what changed in the colours
  schemes:
    type: schemes
    # learns when a teaching process (the danger signal, the movement) is displeased, from
    # the newest novelty of the last 100 steps. A match writes its illusion as it was
    # learned (exp2-positioned writes it on the side where its colours are now). An illusion lasts 15 steps (half a second)
    # after its colours leave the camera's view, so the turn it starts takes the robot's
    # side clear of the object too.
    params: {source: novelty, acts_on: body, match: 0.6, window: 150, recent: 100, capacity: 50,
             hold: 15}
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
  - appraisal.pleasantness -> schemes.pleasantness
  - processes.teaches -> schemes.teaches
  - schemes.pattern -> body.schemes
  - {from: state.state, to: conceptual.stimulus, delay: 1}
  - conceptual_tendency.out -> conceptual.tendency
  - {from: focus.goal, to: conceptual.goal, delay: 1}
  - conceptual.coping -> focus.conceptual
record: [schemes.pattern, schemes.matched, schemes.created, schemes.kept, schemes.destroyed]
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
  summary: [danger_entries, contacts_plate, free_cells_visited, cells_visited, stuck_steps, goal_switches, hit_onsets, schemes]

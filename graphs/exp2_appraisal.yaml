name: exp2-no-schemes
description: >-
  The paper's second model without its scheme box: emotional processes over the IR
  sensors, the camera's colour features, the danger signal and the robot's own movement
  run Scherer's appraisal sequence; the body representation and the internal state store
  its results; goal focus picks one of five goals and goal decision drives the wheels.
  Colours carry no meaning here (their processes are neutral): this is the ablation the
  scheme-learning graphs are measured against.
  Rows of docs/design.md's table of differences: processes, novelty, pleasantness,
  goal significance, coping, internal state, body representation, goals, goal focus, goal
  decision, the state in goal decision, the policeman, movement, the camera.
# The paper's per-step algorithm, line by line, and where each happens in this graph:
#   do first appraisal sequence (-> check sensors)   processes -> appraisal (parts/sec.yaml:
#                                                     novelty, pleasantness, significance,
#                                                     coping)
#   change body representation                        appraisal -> body
#   change state                                      appraisal -> state
#   do schematic process, change body, change state   (not in this graph: exp2 adds them)
#   do second appraisal sequence                      (exp2 adds it)
#   change goal focus                                 focus (from the body and the state)
#   change state                                      (exp2: the second sequence's results)
#   do learning rule                                  (exp2: the schemes)
#   do cognitive process                              focus -> decision -> motors (the
#                                                     body and the state reach both)
# Delayed connections: the goal in focus is chosen after the appraisal within a step, so
# goal significance reads the previous step's goal (focus.goal -> appraisal.goal, delay 1).
# Everything else flows forward within the step; motion is what the last step's motor
# commands did, as the robot's wheel encoders count it.
dt: 0.032
world: city
blocks:
  colour:    {type: colour_features, every: 2}   # the camera's row is read on its steps
  processes:
    type: emotional_processes
    params:
      # tendency -1: an increase displeases (an obstacle closing in, the policeman's
      # signal, wheels that turn without the robot moving); colours are neutral (0).
      # memory: how long a lasting change stays novel: an obstacle seen by the IR is news
      # for half a second, the policeman's signal, a blocked wheel or a colour for two
      processes:
      # sensors: the robot file's groups (ahead, left, right, behind)
        - {name: ir_front, source: ir, sensors: [ahead], side: front, tendency: -1, threshold: 0.04, memory: 16}
        - {name: ir_left, source: ir, sensors: [left], side: left, tendency: -1, threshold: 0.04, memory: 16}
        - {name: ir_right, source: ir, sensors: [right], side: right, tendency: -1, threshold: 0.04, memory: 16}
        - {name: ir_behind, source: ir, sensors: [behind], side: behind, tendency: -1, threshold: 0.04, memory: 16}
        # near contact: the same sensors, only their nearest 60 % (about 30 mm): felt like pain
        - {name: near_front, source: ir, sensors: [ahead], side: front, tendency: -1, threshold: 0.04, band: [0.4, 1], memory: 16}
        - {name: near_left, source: ir, sensors: [left], side: left, tendency: -1, threshold: 0.04, band: [0.4, 1], memory: 16}
        - {name: near_right, source: ir, sensors: [right], side: right, tendency: -1, threshold: 0.04, band: [0.4, 1], memory: 16}
        - {name: colour, source: colour, side: position, tendency: 0, threshold: 0.1, memory: 64}
        # teaches: the schematic level (in exp2) learns from these processes' displeasure
        - {name: danger, source: danger, side: front, tendency: -1, threshold: 0.5, memory: 64, teaches: true}
        - {name: movement, source: movement, side: front, tendency: -1, threshold: 0.3, memory: 64, teaches: true}
  appraisal: {include: parts/sec.yaml, params: {coping: {threshold: 4}}}
  body:      {type: body_representation, params: {gain: 0.3, decay: 0.03}}
  state:     {type: internal_state, params: {smoothing: 0.1, displeasure: 0.3, normal: 0.1}}
  focus:
    type: goal_focus
    params:
      # each goal: the body representation it expects (front, left, right, behind) and
      # the wheel speeds it drives with while the body is as expected
      goals:
        - {name: forward, expected: [0, 0, 0, 0], speed: [10, 10]}
        - {name: turn_left, expected: [1, 0, 0.25, 0], speed: [-8, 8]}
        - {name: turn_right, expected: [1, 0.25, 0, 0], speed: [8, -8]}
        - {name: follow_left_wall, expected: [0, 0.25, 0, 0], speed: [9, 9]}
        - {name: follow_right_wall, expected: [0, 0, 0.25, 0], speed: [9, 9]}
      default: 0
      min_dwell: 20
      hysteresis: 0.05
      coping: -0.3
  decision:
    type: goal_decision
    params:  # wheel speeds per unit of unexpected pressure: the front dominates, a side turns
      # away mostly by slowing the far wheel (less forward motion while turning), the rear nudges
      gains: {front: [-14, -14], left: [8, -16], right: [-16, 8], behind: [2, 2]}
      # the internal state's displeasure urges the goal on: a strongly displeased state
      # (pleasantness -0.3) adds 15 % to the goal's own speed, so the robot does not linger
      # where it is displeased (slowing instead made it linger in narrow passages, where
      # its IR hit onsets rose: docs/design.md, the state in goal decision)
      urgency: 0.5
  hits:      {type: hit_detector, params: {threshold: 900}}   # for the metrics only
connections:   # env: the robot's sensors and motors, typed by its robot file
  - env.camera_row -> colour.rgb
  - env.ir -> processes.ir
  - colour.density -> processes.density
  - colour.position -> processes.position
  - env.danger -> processes.danger
  - env.encoders -> processes.encoders
  - env.commanded -> processes.commanded
  - processes.stimulus -> appraisal.stimulus
  - processes.threshold -> appraisal.threshold
  - processes.tendency -> appraisal.tendency
  - processes.memory -> appraisal.memory
  - {from: focus.goal, to: appraisal.goal, delay: 1}
  - appraisal.significance -> body.significance
  - appraisal.pleasantness -> body.pleasantness
  - processes.side -> body.side
  - appraisal.novelty -> state.novelty
  - appraisal.pleasantness -> state.pleasantness
  - appraisal.significance -> state.significance
  - appraisal.coping -> state.coping
  - body.pattern -> focus.body
  - state.state -> focus.state
  - body.pattern -> decision.body
  - focus.expected -> decision.expected
  - focus.speed -> decision.speed
  - state.state -> decision.state   # both state systems reach goal decision, as goal focus
  - decision.left -> env.left
  - decision.right -> env.right
  - env.ir -> hits.ir
record: [state.state, body.pattern, focus.goal, state.strong_displeasure]
metrics:
  window: 10000
  columns:
    hit_onsets:        {of: hits.onset, agg: sum}
    goal_switches:     {of: focus.switched, agg: sum}
    forward_share:     {of: focus.goal, agg: share, value: forward}
    turn_left_share:   {of: focus.goal, agg: share, value: turn_left}
    turn_right_share:  {of: focus.goal, agg: share, value: turn_right}
    left_wall_share:   {of: focus.goal, agg: share, value: follow_left_wall}
    right_wall_share:  {of: focus.goal, agg: share, value: follow_right_wall}
    displeasures:      {of: state.strong_displeasure, agg: sum}
    state:             {of: state.state, agg: mean}
  plots:
    contacts:
      columns: [hit_onsets, contacts_building, contacts_wall, contacts_plate, danger_entries]
      title: What the robot ran into, per window
      ylabel: onsets per window
    goals:
      columns: [forward_share, turn_left_share, turn_right_share, left_wall_share, right_wall_share]
      title: Share of time per goal
      ylabel: share of steps
    exploration:
      columns: [cells_visited, free_cells_visited, stuck_steps, danger_steps]
      title: Exploration (5 cm cells visited), stuck and in-zone steps
      ylabel: per window
    inner:    # what each check said, and the goal it led to, before the run's end
      kind: timeline
      series: [state.state, body.pattern, focus.goal]
      events:
        - {of: supervisor.contact_onset, label: contact}
        - {of: supervisor.zone_entry, label: zone entry}
        - {of: state.strong_displeasure, label: strong displeasure}
      last: 3000
      title: "The last 3,000 steps: internal state, body representation, goal in focus"
    goal_path:
      kind: trajectory
      color: focus.goal
      events:
        - {of: supervisor.contact_onset, label: contact}
        - {of: supervisor.zone_entry, label: zone entry}
        - {of: state.strong_displeasure, label: strong displeasure}
      last: 20000
      title: The path by the goal in focus
  summary: [danger_entries, contacts_plate, free_cells_visited, cells_visited, stuck_steps, goal_switches, hit_onsets, obstacles_near]

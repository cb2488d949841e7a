name: rl-policy
description: >-
  A trained reinforcement-learning agent at the wheels (the policy block): PPO trained on
  city by benchmarks/rl_baselines.py, with the task reward (this file's model) or with the
  appraisal reward (--set pilot.model=rl/ppo_appraisal.zip). It sees what it saw in
  training, the robot's sensors. The models are bundled: graphs/rl/.
dt: 0.032
world: city
blocks:
  pilot: {type: policy, params: {model: rl/ppo_task.zip}}
  hits:  {type: hit_detector, params: {threshold: 900}}   # for the metrics only, as in exp2
connections:
  - env.ir -> pilot.ir
  - env.camera_row -> pilot.camera_row
  - env.motion -> pilot.motion
  - env.travel -> pilot.travel
  - env.commanded -> pilot.commanded
  - env.encoders -> pilot.encoders
  - env.danger -> pilot.danger
  - pilot.left -> env.left
  - pilot.right -> env.right
  - env.ir -> hits.ir
metrics:
  window: 10000
  columns:
    hit_onsets: {of: hits.onset, agg: sum}

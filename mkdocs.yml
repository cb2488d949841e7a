site_name: appraisal-flow
nav:
  - Home: index.md
  - Graphs: graphs.md
  - Models: models.md
  - Write a block: write-a-block.md
  - Worlds: worlds.md
  - Sweeps: sweeps.md
  - "Reproduction: first experiment": reproduction/exp1.md
  - Benchmarks: benchmarks.md

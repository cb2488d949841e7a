extends: ../extends_loop.yaml
blocks: {}

# expect: parts/loop_b.yaml:1:10: extends/include loop: extends_loop.yaml -> loop_b.yaml -> extends_loop.yaml
extends: parts/loop_b.yaml
blocks: {}

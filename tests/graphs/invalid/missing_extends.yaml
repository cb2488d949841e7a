# expect: 2:10: file not found
extends: no_such_base.yaml
blocks: {}

# expect: parts/bad_base.yaml:3:31: block 'gain': unknown param 'kk'
# expect: 6:14: block 'src': param 'value': Input should be a valid number, unable to parse string as a number (got 'nope') or param 'value': Input should be a valid list
extends: parts/bad_base.yaml
blocks:
  src:
    params: {value: nope}

# expect: 3:18: file not found
blocks:
  seq: {include: parts/nothing_here.yaml}

# expect: 9:20: block 'reflex': param 'motor_table.left[1]': Input should be -20, -10, 0, 10 or 20
# expect: 10:9: block 'reflex': param 'motor_table.rigt': unknown key 'rigt'
name: nested
blocks:
  reflex:
    type: reflex
    params:
      motor_table:
        left: [10, -7]
        rigt: [-10, 10]

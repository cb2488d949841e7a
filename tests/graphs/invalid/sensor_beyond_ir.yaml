# expect: 9:3: block 'quantizer': sensors [8]: the ir input has only 8 readings
# expect: 10:3: block 'hits': threshold 1100 is not below the top reading 1023
# expect: 11:3: block 'vehicle': left_weights has 6 weights for 8 IR readings
name: sensor-beyond-ir
world: arena
blocks:
  ir:        {type: khepera_ir}
  motors:    {type: khepera_motors}
  quantizer: {type: ir_quantizer, params: {sensors: [0, 8]}}
  hits:      {type: hit_detector, params: {threshold: 1100}}
  vehicle:   {type: braitenberg, params: {left_weights: [1, 1, 1, 1, 1, 1]}}
connections:
  - ir.values -> quantizer.ir
  - ir.values -> hits.ir
  - ir.values -> vehicle.ir
  - vehicle.left -> motors.left
  - vehicle.right -> motors.right

# Load case "sag and bounce" (thesis 3.3, 4.3), Elevator 1: the empty car stands at the lowest
# landing with the brakes closed; 89 kg enter at 5 s (eq. 12, saturation 0.2 s) and leave at
# 15 s (Hermite blend, 0.2 s: the thesis gives no unloading time); the ropes' axial stiffness
# is x 0.6 at the lowest floor (thesis 4.3). Measures (cosim.loadcases.sag_bounce): sag, the
# car floor's drop against the landing (mm), and the bounce, acc_z p2p (mg, 80 Hz low-pass).
extends: ../elevator1.yaml
name: sag_bounce
constants:
  load: 0.0                     # (assumed) the thesis gives no load before the 89 kg
components:
  load:
    fmu: ../../fmus_src/elevator_load.py
    interval: 0.001
    parameters:
      mass: 89.0                # (thesis 4.3)
      t_load: 5.0
      t_sat: 0.2
      t_unload: 15.0
      t_unload_duration: 0.2    # (assumed) as the loading's saturation time
  controller:
    parameters:
      start_floor: 1
      target_floor: 1
      t_call: 1.0e3             # no call: the car stands, the brakes hold the sheave
  hoisting:
    parameters:
      initial_position: 0.0
      rope_factor: 0.6          # (thesis 4.3) rope stiffness at the lowest floor
  car:
    parameters:
      initial_position: 0.0
connections:
  add:
    - load.load_change -> car.load_change
experiment:
  stop: 20.0
  record:
    - {variables: ["car.acc_*", "car.position", "car.velocity", "load.load_change"],
       interval: 0.001}
    - {variables: ["*"], interval: 0.01}

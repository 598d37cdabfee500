# Load case "counterweight buffer run" (thesis 3.3, 4.3), Elevator 1: from the 6th floor
# (15 m) the car is sent above the top floor (23 m), so the counterweight meets its buffer at
# full speed. Variant: --set constants.load=630. Measures (cosim.loadcases.buffer_run):
# impact time from motion start, counterweight velocity, buffer force.
extends: ../elevator1.yaml
name: cwt_buffer
constants:
  load: 0.0                     # (thesis 4.3) 0 kg and 630 kg
components:
  controller:
    parameters:
      landings: "0 3 6 9 12 15 18 23"    # a target landing 5 m above the top
      start_floor: 6                      # the 6th floor, 15 m
      target_floor: 8
  hoisting:
    parameters:
      rope_fit_mass: "= car_mass"        # ropes cut for the empty car: loaded and levelled,
                                         # the car side stretches more, the cwt hangs lower
      initial_position: 15.0
  car:
    parameters:
      initial_position: 15.0
experiment:
  stop: 10.0
  record:
    - {variables: ["car.acc_*", "car.position", "car.velocity", "hoisting.cwt_velocity",
                   "hoisting.cwt_position", "hoisting.sheave_speed", "safety.cwt_buffer_force",
                   "safety.cwt_buffer_deflection",
                   "drive.torque", "safety.brake_torque"], interval: 0.001}
    - {variables: ["*"], interval: 0.01}

# Elevator 3 (thesis Table 3): 480 kg, roller guide shoes, 13.26 m travel (+1.05 m pit),
# floor 94 Hz (Table 4). Same platform as the 630 kg car: other geometry and masses, the same
# stiffnesses and damping (facts). Five landings, 3.315 m apart (assumed).
extends: elevator_base.yaml
name: elevator3
constants:
  travel: 13.26
  rated_load: 480.0
  sling_mass: 240.0             # (assumed) scaled with the smaller car
  body_mass: 330.0              # (assumed)
  floor_mass: 30.0              # (assumed)
components:
  controller:
    parameters: {landings: "0 3.315 6.63 9.945 13.26", start_floor: 5, target_floor: 1}
  car: {parameters: {floor_frequency: 94.0}}
  safety: {parameters: {car_buffer_top: -0.33}}
experiment: {stop: 21.0}

# The thesis' sensitivity study (thesis_table5.yaml) on the excitation the nominal model had
# before 2026-12-21 (issue #23), to compare against: the car body's and the motor's white
# forces stationary (a parked car feels them: 30 mg vertical p2p), the lab rails' segment
# description, the lateral body forces at 0.5 N²/Hz. docs/studies.md has both tables.
name: thesis_table5_stationary
extends: thesis_table5.yaml
sets:
  - car.noise_speed=0.0
  - hoisting.noise_speed=0.0
  - car.rail_file=path:../rails/lab_rails.csv
  - car.noise_psd_x=0.5
  - car.noise_psd_y=0.5
  - car.roughness_psd_x=0.0
  - car.roughness_psd_y=0.0

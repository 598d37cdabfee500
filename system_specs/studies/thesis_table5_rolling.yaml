# The thesis' sensitivity study (thesis_table5.yaml) on a candidate excitation for issue #23,
# not yet the nominal one (docs/studies.md says what switching it on changes):
# - the generic excitation (thesis 3.2, 4.2.9: white forces on the car body and the motor)
#   as the rolling it stands for: each PSD holds at 1 m/s and goes as v^3 (a contact over a
#   roughness of spatial PSD k^-n excites a fixed frequency as v^(n-1); rail and race
#   roughness: k^-4), so a parked car is still;
# - rails with the FRA alignment spectrum's shape (W^-4 below 7.6 m; waves above 10 m
#   aligned out; the lab's peak-to-peak), generate_rails.py --spectrum fra --align-length 10;
# - the lateral body forces at 2 N²/Hz (from 0.5): with these rails, about the lateral level
#   of the nominal model at 1 m/s (assumed).
name: thesis_table5_rolling
extends: thesis_table5.yaml
sets:
  - car.noise_speed=1.0
  - hoisting.noise_speed=1.0
  - car.rail_file=path:../rails/fra_rails.csv
  - car.noise_psd_x=2.0
  - car.noise_psd_y=2.0

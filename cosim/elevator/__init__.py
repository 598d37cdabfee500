"""Elevator-specific runs: the thesis' load cases and the thesis check."""

# every generic excitation of the specs off (the white forces and the rails' roughness
# under the shoes), as overrides: what a test or a check sets to see the mechanisms alone
QUIET = {"car.noise_psd": 0.0, "car.noise_psd_x": 0.0, "car.noise_psd_y": 0.0,
         "car.roughness_psd_x": 0.0, "car.roughness_psd_y": 0.0, "hoisting.noise_psd": 0.0}

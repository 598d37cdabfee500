# Labelled synthetic fault data on Elevator 1 (cosim dataset): healthy runs and six faults
# from the effects catalogue at random severities, over random loads, two speeds and both
# directions, 9 m rides between 3 m and 12 m. Independent noise seeds per run. Severities
# start where each fault's signature is a few times the run-to-run noise (see the note).
name: faults_e1
bases:
  E1: ../elevator1.yaml
variants:
  dataset:
    runs_per_class: 14
    seed: 2026
    classes:
      healthy: {}
      flat_roller: {car.flat_roller_depth: {uniform: [1.5e-4, 4.0e-4]}}
      rail_joint_step: {car.rail_step: {uniform: [0.8e-3, 2.0e-3]},
                        car.rail_step_height: {uniform: [6.0, 10.0]}}
      rope_stiffness_loss: {hoisting.rope_factor: {uniform: [0.45, 0.65]}}
      sheave_eccentricity: {hoisting.sheave_eccentricity_h: {uniform: [3.0e-4, 6.0e-4]}}
      load_imbalance: {car.load_offset_x: {uniform: [0.25, 0.45]}}
      lack_of_lubrication: {car.shoe_mu: {uniform: [0.25, 0.4]}}
    nuisance:
      constants.load: {uniform: [100.0, 400.0]}
      constants.speed: {choice: [0.63, 1.0]}
      direction: {choice: [down, up]}
    fixed: ["controller.landings=3 12"]
seeds: {policy: independent, seed: 7}
measures: [p2p, kinematics, bands, statics]
keep_series: false

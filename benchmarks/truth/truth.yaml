# The benchmark's withheld truth: the components that replace ours in any elevator spec
# (`cosim gap-benchmark` writes DIR/specs/LABEL.yaml: the elevator's spec, extended by these).
# The truth hoisting (chain ropes, turning pulleys, compliant brake), the truth drive
# (three-phase machine, current sensors, cogging) and the truth car (yawing car on unilateral
# preloaded rollers against the left and right rails); their numbers come from the
# elevator's constants, as ours do ("path:" values: relative to this folder). Controller and
# safety stay ours: the controller is the installation's software.
components:
  drive:
    replace: true
    fmu: truth_drive.py
    interval: 0.001
    parameters:
      pole_pairs: 20.0
      R: "= R_s"
      L: "= L_s"
      psi: "= psi"
      slots: 36.0
      U_dc: 560.0
      current_bandwidth: 300.0
      control_rate: 10000.0
  hoisting:
    replace: true
    fmu: truth_hoisting.py
    interval: 0.001
    parameters:
      gravity: "= gravity"
      sheave_radius: "= sheave_radius"
      roping: "= roping"
      sheave_inertia: "= sheave_inertia"
      motor_mass: 250.0
      mount_stiffness: 5.6e6
      mount_damping: 3.5e3
      n_ropes: "= n_ropes"
      rope_EA: "= rope_EA"
      rope_density: "= rope_density"
      rope_beta: 1.0e-3
      hitch_stiffness: 2.0e6
      sheave_height: "= sheave_height"
      car_mass_total: "= car_mass + load"
      cwt_mass: "= cwt_mass"
      cwt_top_offset: "= cwt_top_offset"
      cwt_position_at_bottom: "= cwt_position_at_bottom"
      initial_position: "= travel"
      beam_offset: "= beam_offset"
      tc_density: "= tc_density"
      tc_fix_height: "= travel / 2"
      tc_length: "= travel / 2 + 1.5"
      chain_density: "= chain_density"
      chain_length: "= travel + 2"
      traction_mu: 0.2
      masses_per_fall: 10
      motor_noise_psd: 3.0
      motor_noise_speed: 1.0
  car:
    replace: true
    fmu: truth_car.py
    interval: 0.001
    parameters:
      gravity: "= gravity"
      sling_mass: "= sling_mass"
      body_mass: "= body_mass"
      floor_mass: "= floor_mass"
      load: "= load"
      pad_stiffness: 4.0e6
      pad_damping: 6.0e3
      floor_frequency: 87.0
      floor_damping_ratio: 0.03
      initial_position: "= travel"
      beam_offset: "= beam_offset"
      noise_psd: 1.5
      noise_psd_x: 2.0
      noise_psd_y: 2.0
      noise_speed: 1.0
      inertia_x: "= 770.0 * (car_mass + load) / 840.0"
      inertia_y: "= 715.0 * (car_mass + load) / 840.0"
      inertia_z: "= 600.0 * (car_mass + load) / 840.0"   # (assumed) a 1.4 m x 1.1 m plan
      com_height: 1.3
      shoe_top: 1.25
      shoe_bottom: 1.25
      rail_half_gauge: 0.8            # (assumed) rails 1.6 m apart
      shoe_type: 0
      shoe_kx: 2.5e5
      shoe_ky: 2.5e5
      shoe_cx: 700.0
      shoe_cy: 700.0
      shoe_mu: 0.05
      roller_preload: 5.0e-4          # (assumed) lightly set rollers: they lift off rarely
      rail_file: "path:../../system_specs/rails/fra_rails.csv"
      rail_scale_x: 0.7
      rail_scale_y: 0.4

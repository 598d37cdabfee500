# The elevator of the thesis as five FMUs: the base every elevator spec extends.
# Sources of numbers: (thesis §) where the thesis gives them, (facts) where they follow from
# ../../shared/elevator-facts.md, (derived) computed here, (assumed) a plausible value with
# its reason. The elevator specs override the geometry and masses.
name: elevator_base
description: Machine-room-less 2:1 traction elevator, gearless PMSM, as five FMUs

constants:
  gravity: 9.81
  # geometry (heights above the lowest landing)
  travel: 18.0                  # (thesis Table 3) Elevator 1: 18 m (+1.1 m pit)
  overhead: 3.6                 # (assumed) sheave axis above the top landing, MRL headroom
  sheave_height: "= travel + overhead"
  beam_offset: 0.4              # (assumed) underslung car pulleys below the car floor
  cwt_top_offset: 2.5           # (assumed) counterweight frame height to its pulley
  cwt_clearance: 0.3            # (assumed) counterweight run-by with the car at the top
  cwt_position_at_bottom: "= travel + cwt_clearance"
  sheave_radius: 0.17           # (facts) 0.0851 m/rad of car travel = r / 2 for 2:1 roping
  roping: 2.0                   # (facts) 2:1, pulleys under the car and on the counterweight
  # masses
  rated_load: 630.0             # (thesis Table 3)
  load: 80.0                    # (thesis 4.2) nominal run: 80 kg in the car
  sling_mass: 300.0             # (assumed) sling, pulley beam, pulleys, shoes, safety gear
  body_mass: 420.0              # (assumed) car body and door without the floor panel
  floor_mass: 40.0              # (assumed) the floor's centre panel
  car_mass: "= sling_mass + body_mass + floor_mass"
  balance: 0.3333333333333333   # (facts) (cwt - empty car) / rated load: 210 kg / 630 kg
  cwt_mass: "= car_mass + balance * rated_load"
  # ropes, cable, chain
  n_ropes: 4.0                  # (thesis 4.2)
  # (calibrated, thesis 4.3.1: sag 2.24 mm with 89 kg) 8 mm rope, 26 mm² metallic: 83 GPa,
  # within a stranded rope's 65-100 GPa on its metallic area (2.6e6, 100 GPa, gave 1.91 mm)
  rope_EA: 2.15e6
  rope_density: 0.23            # (assumed) 8 mm steel rope, kg/m
  tc_density: 0.435             # (thesis 4.2) travelling cable
  chain_density: 0.0            # (thesis 4.2) no compensation chain
  # machine
  # (derived) rotor and sheave of a gearless disc machine of this class (about 300 N·m):
  # a ring-like rotor of about 60 kg at 0.28 m radius (4.7 kg·m²) and a 340 mm steel sheave
  # with its brake disc (about 1.3 kg·m²). It was 12 kg·m² (a machine two sizes larger) until
  # the car buffer run showed the sheave, then 1660 kg at the car, spinning on through the
  # impact while the rope slipped 0.5 m over it.
  sheave_inertia: 6.0
  # motor version 1 (0.63 and 1 m/s) or 2 (1.6 and 1.75 m/s): the same masses, inertias and
  # mount (thesis 4.2.3), a winding for the higher speed: back-EMF at 1.75 m/s within the
  # inverter's 323 V, so a lower flux linkage, resistance and inductance (assumed)
  motor_version: 1
  psi: "= 1.1 - 0.45 * (motor_version - 1)"        # Wb: 1.1 (v1), 0.65 (v2)
  R_s: "= 1.5 - 0.95 * (motor_version - 1)"        # Ohm: 1.5 (v1), 0.55 (v2)
  L_s: "= 0.03 - 0.0195 * (motor_version - 1)"     # H: 0.03 (v1), 0.0105 (v2)
  torque_max: 900.0             # (assumed) about 2x the largest static imbalance
  # profile (thesis 4.2)
  speed: 1.0
  acceleration: 0.5
  jerk: 0.64

components:
  controller:
    fmu: ../fmus_src/elevator_controller.py
    # 1 ms: a real drive controller runs at kHz; a torque demand held for 10 ms would
    # put a line at 100 Hz, in the floor-mode band.
    interval: 0.001
    parameters:
      landings: "0 3 6 9 12 15 18"    # (facts) seven landings 3 m apart
      start_floor: 7
      target_floor: 1
      t_call: 0.5
      speed: "= speed"
      acceleration: "= acceleration"
      jerk: "= jerk"
      final_jerk_distance: 0.0      # (thesis 3.2 names it, gives none) 0: the nominal jerk
      sheave_radius: "= sheave_radius"
      roping: "= roping"
      gravity: "= gravity"
      car_mass: "= car_mass"
      load: "= load"
      cwt_mass: "= cwt_mass"
      sheave_inertia: "= sheave_inertia"
      n_ropes: "= n_ropes"
      rope_density: "= rope_density"
      sheave_height: "= sheave_height"
      beam_offset: "= beam_offset"
      cwt_top_offset: "= cwt_top_offset"
      cwt_position_at_bottom: "= cwt_position_at_bottom"
      tc_density: "= tc_density"
      tc_fix_height: "= travel / 2"
      tc_length: "= travel / 2 + 1.5"
      chain_density: "= chain_density"
      chain_length: "= travel + 2"
      speed_bandwidth: 3.0          # (assumed) speed loop well below the 5-7 Hz rope mode
      position_gain: 2.0            # (assumed)
      torque_max: "= torque_max"
  drive:
    fmu: ../fmus_src/elevator_drive.py
    # 1 ms exchange; inside, the current loop is sampled at 10 kHz (control_rate).
    interval: 0.001
    parameters:
      pole_pairs: 20.0              # (facts) supply 37.45 Hz / rotation 1.87 Hz
      R: "= R_s"                    # (assumed) EcoDisc-class stator resistance
      Ld: "= L_s"                   # (assumed) surface magnets: Ld = Lq
      Lq: "= L_s"
      psi: "= psi"                  # (derived) v1: 33 N·m/A, about 17 A at the peak demand
      slots: 36.0                   # (facts) slot line 67.4 Hz / 1.87 Hz rotation
      U_dc: 560.0                   # (assumed) 400 V mains, rectified
      current_bandwidth: 300.0      # (assumed)
      control_rate: 10000.0         # (assumed) PWM-synchronous sampling
  hoisting:
    fmu: ../fmus_src/elevator_hoisting.py
    # 1 ms across the rope cut: 7x below the stiffest rope-car mode's period (top: ~40 Hz
    # beam on short ropes); internal step 0.5 ms: 12x below the short counterweight ropes'
    # and 8x below the mount's periods (symplectic Euler, stable to w h = 2).
    interval: 0.001
    parameters:
      gravity: "= gravity"
      sheave_radius: "= sheave_radius"
      roping: "= roping"
      sheave_inertia: "= sheave_inertia"
      motor_mass: 250.0             # (assumed) stationary parts on the bed plate
      mount_stiffness: 5.6e6        # (derived) with the ropes' share and mass, the mount
                                    # mode at 24 Hz (thesis 3.2: 24.63 Hz in FE, 24 Hz seen;
                                    # the thesis check's 23.9 Hz; 4.8e6 gave 22.5 Hz)
      mount_damping: 3.5e3          # (assumed) about 5 % of critical
      n_ropes: "= n_ropes"
      rope_EA: "= rope_EA"
      rope_density: "= rope_density"
      rope_beta: 1.0e-3             # (assumed) 1.5-3 % damping on the 5-8 Hz rope modes
      rope_waves_to: 160.0          # ropes with mass: their longitudinal modes to 160 Hz
                                    # (the analysed bands' top), the rest of their mass at
                                    # their ends (39 Hz and up on Elevator 1's 43 m car side)
      hitch_stiffness: 2.0e6        # (assumed) rope fixation springs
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
      traction_mu: 0.2              # (assumed) equivalent friction of an undercut groove
      internal_step: 5.0e-4
      noise_psd: 3.0                # (assumed) motor excitation the ideal machine lacks (its
                                    # bearings rolling); with the car's, about 30 mg vertical
                                    # p2p at 1 m/s
      noise_speed: 1.0              # (assumed) the PSD holds at 1 m/s and goes as v^3 (a
                                    # race's roughness falls as k^-4): still at rest
  car:
    fmu: ../fmus_src/elevator_car.py
    # 1 ms; pads and the floor mode are inside, stepped exactly.
    interval: 0.001
    parameters:
      gravity: "= gravity"
      sling_mass: "= sling_mass"
      body_mass: "= body_mass"
      floor_mass: "= floor_mass"
      load: "= load"
      pad_stiffness: 4.0e6          # (assumed) car isolation near 13 Hz
      pad_damping: 6.0e3            # (assumed) about 6 % of critical
      floor_frequency: 87.0         # (thesis Table 4) Elevator 1
      floor_damping_ratio: 0.03     # (assumed)
      initial_position: "= travel"
      beam_offset: "= beam_offset"
      # the car body's excitation (thesis 3.2: white forces), as the shoes rolling on the
      # rails' surface: each PSD holds at 1 m/s and goes as v^3 (a contact over roughness of
      # spatial PSD k^-n excites a fixed frequency as v^(n-1); rail roughness: k^-4), so a
      # parked car is still (the thesis check: below 5 mg)
      noise_psd: 1.5                # (assumed) vertical; about 30 mg p2p at 1 m/s with the motor's
      noise_psd_x: 0.0              # laterally the roughness below, through the shoes
      noise_psd_y: 0.0
      # (assumed) the rails' surface roughness under each shoe, white to 500 Hz at 1 m/s: 8e-12
      # m²/Hz is 2 N²/Hz on the body through four rollers of 250 N/mm, about the thesis'
      # lateral level at 1 m/s with the rails below (they give 2-3 mg); through the sliding
      # shoes' 325 / 175 N/mm it is 1.69 / 0.49 of that (thesis 4.1.3: sliding x higher, y
      # lower, by their stiffness)
      roughness_psd_x: 8.0e-12
      roughness_psd_y: 8.0e-12
      noise_speed: 1.0              # (assumed) see above
      # lateral: the rigid car on four guide shoes, 2.5 m apart (thesis 3.2)
      inertia_x: "= 770.0 * (car_mass + load) / 840.0"   # (assumed) a 3 m x 1.4 m body
      inertia_y: "= 715.0 * (car_mass + load) / 840.0"   # (assumed) a 3 m x 1.1 m body
      com_height: 1.3               # (assumed) centre of mass above the car floor
      shoe_top: 1.25                # (facts) shoes about 2.5 m apart, about the centre
      shoe_bottom: 1.25
      shoe_kx: 2.5e5                # (thesis 3.2.1) roller shoes: 250 N/mm in x and y
      shoe_ky: 2.5e5
      shoe_cx: 700.0                # (assumed) about 6 % of critical on the lateral modes
      shoe_cy: 700.0
      shoe_mu: 0.05                 # (thesis 3.2.1) roller shoes
      # synthetic rails with the FRA alignment spectrum's shape (W^-4 below 7.6 m, waves over
      # 10 m aligned out) and the lab's peak-to-peak (generate_rails.py --spectrum fra
      # --align-length 10); lab_rails.csv is the thesis' segment description
      rail_file: "path:rails/fra_rails.csv"
      rail_average: 1               # (thesis 4.1) left/right average, scaled:
      rail_scale_x: 0.7             #   0.7 in x: 0.75 mm max p2p
      rail_scale_y: 0.4             #   0.4 in y: 0.70 mm max p2p
  safety:
    fmu: ../fmus_src/elevator_safety.py
    # 1 ms: buffer contact (about 3-10 Hz against the car's mass) and the governor.
    interval: 0.001
    parameters:
      shutdown_speed: "= 1.1 * speed"
      trip_speed: "= 1.25 * speed"
      gear_force: 2.0e4             # (assumed) about 0.6 g of retardation
      brake1_torque: 350.0          # (thesis 4.3) 350 N·m per pad, two pads
      brake2_torque: 350.0
      brake1_delay: 0.15            # (assumed)
      brake2_delay: 0.2             # (assumed)
      brake_lift_delay: 0.3         # (assumed)
      car_buffer_top: -0.35         # (assumed) run-by of the car below the lowest landing
      cwt_buffer_top: 0.0           # (derived) run-by cwt_clearance with the car at the top
      # buffers: the thesis' buffer as 3.2 describes it, a polynomial spring and a damping
      # force (plotted apart), so a Kelvin-Voigt buffer F = F_k(d) + c d'. Its damping
      # carries the impact: c v at first contact, whatever the mass behind it, which is what
      # 4.3.2 reports (the peak "close to -4e4 N" at 0 and 630 kg alike, the 630 kg force
      # higher once the impact has spread; the car's velocity "has come to zero" before the
      # counterweight pulls it up). A spring alone (or Hunt-Crossley hysteresis, which has no
      # force at contact) gives a 1.5x higher peak at 630 kg (1.8x the impact energy).
      # (assumed) the spring: a progressive F_k = k1 d + k3 d^3 (polyurethane, EN 81-20 up
      # to 1 m/s), kept at the scale Fig. 52's peak had set when the spring carried it
      # alone; with the damping the empty car (1000 kg) compresses it 16 mm
      car_buffer_coefficients: "9.3e5 0 1.49e8 0 0 0 0"
      cwt_buffer_coefficients: "9.3e5 0 1.49e8 0 0 0 0"   # (assumed) the same buffer
      # (calibrated, thesis Fig. 52) c = 4e4 N / 1 m/s: the peak at a 1 m/s impact; a mass
      # of 760 kg met at 1 m/s leaves it at 0.20 m/s (solve_ivp, tests/test_fmus_alone.py)
      car_buffer_damping: 4.0e4
      cwt_buffer_damping: 4.0e4     # (assumed) the same buffer
      car_buffer_hysteresis: 0.0
      cwt_buffer_hysteresis: 0.0

connections:
  - controller.torque_ref -> drive.torque_ref
  - hoisting.sheave_speed -> drive.speed
  - hoisting.sheave_speed -> controller.sheave_speed
  - car.position -> controller.position
  - drive.torque -> hoisting.torque
  - car.beam_position -> hoisting.beam_position
  - car.beam_velocity -> hoisting.beam_velocity
  - car.position -> hoisting.car_position
  - hoisting.rope_force -> car.rope_force
  - hoisting.hang_force -> car.hang_force
  - car.position -> safety.car_position
  - car.sling_velocity -> safety.car_velocity
  - hoisting.cwt_position -> safety.cwt_position
  - hoisting.cwt_velocity -> safety.cwt_velocity
  - controller.brake_lift -> safety.brake_lift
  - safety.brake_torque -> hoisting.brake_torque
  - safety.sto -> drive.sto
  - safety.gear_force_out -> car.gear_force
  - safety.car_buffer_force -> car.buffer_force
  - safety.cwt_buffer_force -> hoisting.cwt_buffer_force

experiment:
  stop: 25.0
  step: 0.001
  algorithm: gauss-seidel
  seed: 1
  record:
    - {variables: ["car.acc_*", "car.position", "car.velocity"], interval: 0.001}
    - {variables: ["*"], interval: 0.01}

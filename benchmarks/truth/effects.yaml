# What the gap benchmark may put into the truth (`cosim gap-benchmark`), as data: cosim reads
# this file, never the truth's code. Per catalogue effect: the severity s drawn per case (in
# the catalogue's units), the truth's own parameters it sets (expressions of s and of the
# draws in `draw`), and the catalogue parameters the truth then equals (what the fit is
# scored against; parameters left out, such as a phase, are not scored).
# Effects left out of the benchmark, and why:
#   guide_shoe_friction, load_imbalance: no significant gap in the benchmark's rides at any
#     severity in bounds (bench_diagnose_self: the shoes' normal force is small without a
#     preload; an off-centre load tilts a car on rollers by microradians);
#   shoe_clearance: sliding shoes only; brake_torque: buffer runs and emergency stops only;
#   profile_mismatch: the recording's sidecar gives the profile the model reproduces.
elevators:      # label: our spec the truth extends (by truth.yaml), the fitting ride's floors
                # (the held-out ride goes back), its stop time, the truth's own numbers
  E1: {spec: ../../system_specs/elevator1.yaml, floors: [3, 1], stop: 14.0}
  E3: {spec: ../../system_specs/elevator3.yaml, floors: [3, 1], stop: 14.0,
       truth: {car.floor_frequency: 94.0}}
effects:
  slot_torque_ripple:           # cogging of the truth machine (with its 2nd harmonic)
    severity: [18.0, 28.0]
    truth: {drive.cogging: "= s"}
    catalogue: {drive.ripple_slot: "= s"}
  supply_torque_ripple:         # a current-sensor offset: 1.5 p psi sqrt(4/3) = 38.1 N.m/A,
    severity: [18.0, 28.0]      # of which the current loop lets 97 % through at 37 Hz
    truth: {drive.sensor_offset_a: "= s / 37.0"}    # (0.5 A: 18.5 N.m, truth_drive alone)
    catalogue: {drive.ripple_supply: "= s"}
  sheave_eccentricity:          # the groove centre off the axis
    severity: [5.0e-4, 9.0e-4]      # and its angle at the start, any
    draw: {a: [-3.14159, 3.14159]}
    truth: {hoisting.groove_runout: "= s", hoisting.groove_runout_angle: "= a"}
    catalogue: {hoisting.sheave_eccentricity_h: "= s * cos(a)",
                hoisting.sheave_eccentricity_v: "= s * sin(a)"}
  rope_stiffness:               # aged ropes
    severity: [0.45, 0.6]
    truth: {hoisting.rope_ageing: "= s"}
    catalogue: {hoisting.rope_factor: "= s"}
  motor_mount_stiffness:        # a soft (worn) bed-plate mount
    severity: [1.2e6, 2.0e6]
    truth: {hoisting.mount_stiffness: "= s"}
    catalogue: {hoisting.mount_stiffness: "= s"}
  counterweight_mass:
    severity: [0.48, 0.58]
    truth: {constants.balance: "= s"}
    catalogue: {constants.balance: "= s"}
  floor_mode:
    severity: [100.0, 115.0]
    truth: {car.floor_frequency: "= s"}
    catalogue: {car.floor_frequency: "= s"}
  roller_preload:
    severity: [1.5e-3, 2.5e-3]
    truth: {car.roller_preload: "= s"}
    catalogue: {car.roller_preload: "= s"}
  flat_roller:
    severity: [4.0e-4, 8.0e-4]
    truth: {car.flat_depth: "= s"}
    catalogue: {car.flat_roller_depth: "= s"}
  rail_misalignment:            # both axes worse by one factor
    severity: [2.0, 2.8]
    truth: {car.rail_scale_x: "= 0.7 * s", car.rail_scale_y: "= 0.4 * s"}
    catalogue: {car.rail_scale_x: "= 0.7 * s", car.rail_scale_y: "= 0.4 * s"}
  rail_joint_step:              # one rail's joint stands off (either rail, either axis) at
    severity: [2.0e-4, 8.0e-4]  # any height a shoe level passes in the fitting ride (E1:
    # the bottom shoes, 0.05 m over the floor, pass 0.05-6.05 m, the top ones, 2.55 m over
    # it, 2.55-8.55 m; E3 to 9.2 m), so in any phase of it; a step of 0.2 mm, four times a
    # filed joint's, lifts the lateral by about 15 mg for a moment (1.5 mm: 111 mg, E1 y)
    draw: {h: [0.3, 8.3], sg: [-1, 1], rail: [0, 1], ax: [0, 1]}
    truth: {car.rail_step_height: "= h", car.rail_step: "= s * sg", car.rail_step_rail: "= rail",
            car.rail_step_axis: "= ax"}
    catalogue: {car.rail_step_height: "= h", car.rail_step: "= s * sg"}
  sensor_tilt:
    severity: [0.015, 0.035]
    draw: {sx: [-1, 1], sy: [-1, 1]}
    truth: {car.sensor_tilt_x: "= s * sx", car.sensor_tilt_y: "= 0.7 * s * sy"}
    catalogue: {car.sensor_tilt_x: "= s * sx", car.sensor_tilt_y: "= 0.7 * s * sy"}
outside:                        # effects no catalogue entry names: the verdict is unexplained
  bearing_defect:               # an outer-race defect of the motor bearing, 7.3 x rotation
    severity: [200.0, 400.0]
    truth: {hoisting.bearing_defect_force: "= s"}
    where: {channels: [acc_z, motor_torque], frequency: "= 7.3 * speed / (2 * pi * 0.085)"}
  door_panel_mode:              # a loose door panel rattling on its hangers
    severity: [32.0, 38.0]
    truth: {car.door_mass: 20.0, car.door_frequency: "= s", car.door_noise_psd: 200.0}
    where: {channels: [acc_x], frequency: "= s"}
pairs:                          # two effects at once, from different parts of the elevator,
  # on an elevator where each is observable alone (J / floor in the benchmark of seed
  # 1385953533: E1 eccentricity 7.5, floor mode 3.6, supply 3.3, tilt 5.6; E3 slot 3.1,
  # rails 3.9, eccentricity 9.2, flat roller 5.1; not observable at these severities: mount,
  # counterweight, preload, rope ageing, and E3's floor mode, 107 Hz above the bands)
  - {effects: [slot_torque_ripple, rail_misalignment], elevator: E3}
  - {effects: [sheave_eccentricity, floor_mode], elevator: E1}
  - {effects: [supply_torque_ripple, sensor_tilt], elevator: E1}
  - {effects: [sheave_eccentricity, flat_roller], elevator: E3}
  - {effects: [rail_joint_step, supply_torque_ripple], elevator: E1}   # a position in a pair
leave_one_out:                  # the true effect (and its confusable class) withheld
  - {effects: [slot_torque_ripple], elevator: E1}
  - {effects: [sensor_tilt], elevator: E1}
  - {effects: [rail_misalignment], elevator: E3}
nuisance:                       # no catalogue entry names these
  sensor_noise_psd: [0.5e-6, 2.0e-6]      # (m/s^2)^2/Hz, the recording's sensor
  clock_offset: [-0.3, 0.3]               # s, the recording's clock against the ride
  load: [0.0, 300.0]                      # kg in the car
  load_stated_to: 10.0                    # kg: the sidecar states it to the nearest 10 kg,
                                          # as counted test weights (its error, sd 2.9 kg,
                                          # is below the car body's tolerance, sd 8.4 kg)
  jitter:                                 # relative sd, the truth's parameters
    constants.body_mass: 0.015
    constants.sling_mass: 0.015
    hoisting.cwt_mass: 0.007
    hoisting.rope_EA: 0.02
    hoisting.sheave_inertia: 0.03
    car.pad_stiffness: 0.03
    car.shoe_kx: 0.03
    car.shoe_ky: 0.03

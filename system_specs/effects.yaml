# The catalogue of unmodelled effects. Each effect is physics in
# the FMUs, set by parameters; at its neutral value the run is the nominal run.
# status: "in the FMUs" (the parameters exist and act) or "to build" (named here, not yet
# physics: the diagnosis must not offer it until it is). 17 are in the FMUs; each one's
# signature is checked in tests/test_effects.py. located (a parameter's, optional): a position
# (a height, fitted by the effect's `locate:`) or a discrete choice made with it (a channel).
# parameters: spec parameter (component.parameter or constants.name) -> unit, neutral value,
# bounds. signature: where it shows. observability: what makes it visible; confusable: what
# else looks like it, and what tells them apart. rides (optional): the only kinds of ride
# that can show it (normal ride, buffer run, emergency stop, brake test; default all).
# channels: the recording's channels where it can show (the diagnosis probes an effect
# only where one of them carries a gap; benchmarks/bench_footprints.py checks at the
# bounds that an effect moves no other beyond its noise).
# tolerances: what the nominal model cannot know better (1 sd, relative), with its reason:
# the diagnosis jitters them in its replicate runs, so a gap they explain is no gap.
tolerances:
  constants.body_mass: 0.02       # car body and door weighed at delivery, not as fitted
  constants.sling_mass: 0.02
  constants.cwt_mass: 0.01        # filled to balance, weighed by the installer
  hoisting.sheave_inertia: 0.1    # rotor and sheave: a datasheet figure; ropes turn with it
                                  # (the machine's: the drive's speed loop keeps its setting)
  constants.rope_EA: 0.03         # rope modulus: a catalogue range
  car.pad_stiffness: 0.05         # rubber isolation pads
  car.shoe_kx: 0.05               # roller guide shoes' springs
  car.shoe_ky: 0.05
effects:
  rail_misalignment:
    what: The guide rails are straighter or more crooked than the profile modelled, per axis.
    status: in the FMUs
    channels: [acc_x, acc_y]   # the shoes' forces are lateral
    parameters:
      car.rail_scale_x: {unit: "1", neutral: 0.7, bounds: [0.0, 3.0]}
      car.rail_scale_y: {unit: "1", neutral: 0.4, bounds: [0.0, 3.0]}
    signature: lateral acc_x / acc_y at constant speed, 0.5-10 Hz, locked to shaft position
    observability: accelerations of one run; up and down runs show it at the same heights
    # (the guide shoes' stiffness, which the catalogue does not hold, would look alike: it
    # scales all lateral bands, where misalignment follows the rail joints every 2.5 m)
    confusable: {}
  rail_joint_step:
    what: A step offset between two rail sections at one joint.
    status: in the FMUs
    channels: [acc_x, acc_y]   # as the rails
    parameters:
      car.rail_step_height: {unit: m, neutral: -1.0e9, bounds: [0.0, 75.0], located: height}
      car.rail_step: {unit: m, neutral: 0.0, bounds: [-0.003, 0.003]}
      car.rail_step_channel: {unit: "1", neutral: 1, bounds: [0, 3], located: channel}
    # its height is fitted (cosim.diagnosis.position): the lateral residual at every shoe
    # pass, as the model's own step response placed where each level of shoes meets the
    # step (shoes: the levels' heights over the car's floor, over the component's
    # parameters), both levels and any phase of the ride; the channel: the lateral axis
    # whose channel group carries the least p (either rail: a sensor at the floor's centre
    # cannot tell which)
    locate: {shoes: ["com_height + shoe_top", "com_height - shoe_bottom"], component: car,
             channel: {acc_x: 0, acc_y: 1}}
    signature: a lateral transient when the top and then the bottom shoes pass, 2.5 m apart
    observability: accelerations, up and down runs (locked to the same heights)
    confusable: {flat_roller: "a flat roller repeats every roller revolution, a step once per pass"}
  sheave_eccentricity:
    what: Radial run-out of the traction sheave, once per sheave revolution (1.87 Hz at 1 m/s).
    status: in the FMUs
    channels: [acc_z, motor_torque]   # the ropes' length at the sheave's order
    parameters:
      # the groove centre's offset as a vector (horizontal, vertical at the start): both
      # enter the ride linearly, so the phase is fitted from any start
      hoisting.sheave_eccentricity_h: {unit: m, neutral: 0.0, bounds: [-0.001, 0.001]}
      hoisting.sheave_eccentricity_v: {unit: m, neutral: 0.0, bounds: [-0.001, 0.001]}
    signature: "hoisting.sheave_runout, then acc_z and motor torque at the rotation frequency
      v R / (2 pi r) (1.87 Hz at 1 m/s); locked to the sheave angle, so to shaft position"
    observability: acc_z at constant speed (a long window, the line is low); motor torque;
      two speeds move the line with the rotation
    confusable: {supply_torque_ripple: "the ripple sits at 20x the rotation frequency"}
  supply_torque_ripple:
    what: Air-gap torque harmonic at the supply frequency (pole pairs x rotation) and its 2nd harmonic.
    status: in the FMUs
    channels: [acc_z, motor_torque]   # the air-gap torque, up the ropes
    parameters:
      drive.ripple_supply: {unit: N.m, neutral: 0.0, bounds: [0.0, 30.0]}
      drive.ripple_supply2: {unit: N.m, neutral: 0.0, bounds: [0.0, 30.0]}
    signature: lines at 37.45 and 74.9 Hz (1 m/s) in drive.torque, then acc_z; scale with speed
    observability: acc_z at constant speed; motor torque if recorded
    confusable: {slot_torque_ripple: "slot lines sit at 36x rotation, supply at 20x"}
  slot_torque_ripple:
    what: Cogging / slot harmonic of the torque (slots x rotation).
    status: in the FMUs
    channels: [acc_z, motor_torque]   # as the supply ripple
    parameters:
      drive.ripple_slot: {unit: N.m, neutral: 0.0, bounds: [0.0, 30.0]}
    signature: a line at 67.4 Hz at 1 m/s in drive.torque and acc_z
    observability: acc_z at constant speed
    confusable: {floor_mode: "the slot line moves with speed, the floor mode does not"}
  rope_stiffness:
    what: The ropes' axial stiffness differs (ageing; the thesis' 0.6 near the lowest floor).
    status: in the FMUs
    channels: [acc_z, motor_torque, position, velocity]   # the car on its ropes, the stretch
    parameters:
      hoisting.rope_factor: {unit: "1", neutral: 1.0, bounds: [0.4, 1.5]}
    signature: the car's vertical mode (4.6-7.8 Hz along the shaft) shifts by sqrt(factor)
    observability: acc_z, standstill loading or jerk phases; stronger near the bottom (long ropes)
    confusable: {floor_mode: "the floor mode is near 80-100 Hz, the rope mode below 10 Hz"}
  floor_mode:
    what: The floor's local eigenfrequency and damping differ.
    status: in the FMUs
    channels: [acc_z]   # the floor under the sensor
    parameters:
      car.floor_frequency: {unit: Hz, neutral: 87.0, bounds: [60.0, 120.0]}
      car.floor_damping_ratio: {unit: "1", neutral: 0.03, bounds: [0.005, 0.2]}
    signature: the acc_z peak near 80-100 Hz moves or widens; does not move with speed
    observability: acc_z at 250 Hz or more sampling
    confusable: {slot_torque_ripple: "moves with speed"}
  motor_mount_stiffness:
    what: The bed-plate / motor mount is stiffer or softer (shifts the ~24 Hz mode).
    status: in the FMUs
    channels: [acc_z, motor_torque]   # the machine on its bed plate, the ropes
    parameters:
      hoisting.mount_stiffness: {unit: N/m, neutral: 5.6e6, bounds: [1.0e6, 2.0e7]}
    signature: the acc_z peak near 24 Hz moves as the square root of the stiffness
    observability: acc_z, any run
    confusable: {}
  guide_shoe_friction:
    what: Friction between shoes and rails (lack of lubrication).
    status: in the FMUs
    channels: [motor_torque, acc_z]   # a force along the rails
    parameters:
      car.shoe_mu: {unit: "1", neutral: 0.05, bounds: [0.0, 0.4]}
    signature: motor torque offset at constant speed, opposite in up and down runs
    observability: motor torque, up and down runs; not visible in accelerations alone
    confusable: {counterweight_mass: "a counterweight offset has the same sign up and down"}
  roller_preload:
    what: The roller guides' opposed rollers are preloaded (about 1 mm in reality, none in the
      thesis' model); beyond the preload one roller lifts off and the shoe's stiffness halves.
    status: in the FMUs
    channels: [motor_torque, acc_z, acc_x, acc_y]   # friction along, stiffness across
    parameters:
      car.roller_preload: {unit: m, neutral: 0.0, bounds: [0.0, 0.003]}
    signature: "more shoe friction at any displacement (normal force k p per shoe and axis):
      a motor torque offset opposite in up and down runs; where the car's shoe displacement
      exceeds the preload (load off centre, large rail deviations) the lateral modes soften"
    observability: motor torque in up and down runs; lateral accelerations with the load off
      centre
    confusable: {guide_shoe_friction: "friction alone does not soften the lateral modes; the
      preload's torque offset does not change with the friction coefficient's lubrication"}
  shoe_clearance:
    what: Sliding guide shoes with free play (about 1 mm in x in reality) that strike the rail
      at each side.
    status: in the FMUs
    channels: [acc_x, acc_y]   # the car's lateral guidance
    parameters:
      car.shoe_clearance_x: {unit: m, neutral: 0.0, bounds: [0.0, 0.003]}
      car.shoe_clearance_y: {unit: m, neutral: 0.0, bounds: [0.0, 0.003]}
    signature: "no shoe force inside the play, impacts at its ends: broadband lateral bursts
      where the rail deviation or a moment moves the car across the play; a static tilt of
      the load's moment larger by clearance / (2 shoe lever)"
    observability: lateral accelerations at constant speed; standstill with the load moved
    confusable: {rail_joint_step: "clearance impacts follow the rail shape, not single joints"}
  flat_roller:
    what: A flat spot on one guide roller, an impulse once per roller revolution, v / (pi d);
      a roller of about 72 mm explains the thesis' 4.45 Hz line.
    status: in the FMUs
    channels: [acc_x, acc_y]   # one shoe's lateral force
    parameters:
      car.flat_roller_depth: {unit: m, neutral: 0.0, bounds: [0.0, 0.001]}
      car.flat_roller_diameter: {unit: m, neutral: 0.072, bounds: [0.064, 0.08]}  # the
        # shoe's datasheet gives it; tread wear takes a few mm (wider, a probe moves
        # the line by a third and its slope means nothing)
      car.flat_roller_shoe: {unit: "1", neutral: 0, bounds: [0, 3]}
      car.flat_roller_axis: {unit: "1", neutral: 0, bounds: [0, 1]}
    signature: "car.flat_roller_contact, then that shoe's force and the lateral acc of its
      axis: a line at v / (pi d) (4.42 Hz at 1 m/s, d = 72 mm) and its harmonics, at constant
      speed; periodic in shaft position with period pi d"
    observability: lateral accelerations at two speeds (the line moves with speed)
    confusable: {rail_joint_step: "a step is once per pass, the flat roller periodic"}
  brake_torque:
    what: The brake holds with another torque (number of pads).
    status: in the FMUs
    channels: [acc_z, motor_torque, position, velocity]   # the stop
    parameters:
      safety.brake1_torque: {unit: N.m, neutral: 350.0, bounds: [0.0, 800.0]}
      safety.brake2_torque: {unit: N.m, neutral: 350.0, bounds: [0.0, 800.0]}
    signature: "buffer runs and emergency stops: the stop distance and the rebound; the static
      brake test at 125 % load: one pad (350 N.m) lets the car sink, two hold it"
    observability: buffer run, emergency stop or static brake test with position and velocity
    rides: [buffer run, emergency stop, brake test]   # the diagnosis does not try it on others
    confusable: {}
  load_imbalance:
    what: The in-car load sits off centre, tilting the car and preloading the shoes.
    status: in the FMUs
    channels: [acc_x, acc_y, motor_torque]   # a static tilt, the shoes' friction
    parameters:
      car.load_offset_x: {unit: m, neutral: 0.0, bounds: [-0.5, 0.5]}
      car.load_offset_y: {unit: m, neutral: 0.0, bounds: [-0.5, 0.5]}
    signature: static lateral offsets of g sin(tilt) at standstill; more shoe friction
    observability: accelerations at standstill (DC sensor); motor torque
    confusable: {sensor_tilt: "load tilt changes with the load, a tilted sensor does not"}
  counterweight_mass:
    what: The counterweight mass differs (balancing ratio).
    status: in the FMUs
    channels: [motor_torque, acc_z, position, velocity]   # the torque's level, the speed loop
    parameters:
      constants.balance: {unit: "1", neutral: 0.3333333333333333, bounds: [0.2, 0.6]}
    signature: motor torque offset, the same sign up and down; vertical p2p least near 50 %
    observability: motor torque; several loads
    confusable: {guide_shoe_friction: "friction changes sign with direction"}
  profile_mismatch:
    what: The drive's real speed, acceleration and jerk differ from the nominal profile.
    status: in the FMUs
    channels: [position, velocity, acc_z, motor_torque, acc_x, acc_y]   # the whole ride
    parameters:
      constants.speed: {unit: m/s, neutral: 1.0, bounds: [0.3, 2.0]}
      constants.acceleration: {unit: m/s2, neutral: 0.5, bounds: [0.2, 1.2]}
      constants.jerk: {unit: m/s3, neutral: 0.64, bounds: [0.3, 2.0]}
    signature: "kinematics: ride time, phase durations, acc_z plateaus"
    observability: acceleration alone (integrated), position and velocity where recorded
    confusable: {}
  sensor_tilt:
    what: The accelerometer is mounted tilted on the floor (gravity leaks into the lateral axes).
    status: in the FMUs
    channels: [acc_x, acc_y]   # g and the car's acceleration into the lateral axes
    parameters:
      car.sensor_tilt_x: {unit: rad, neutral: 0.0, bounds: [-0.05, 0.05]}
      car.sensor_tilt_y: {unit: rad, neutral: 0.0, bounds: [-0.05, 0.05]}
    signature: constant lateral offsets of g sin(tilt) at standstill, the same at every load
    observability: DC accelerometer at standstill, two loads
    confusable: {load_imbalance: "load tilt changes with the load"}

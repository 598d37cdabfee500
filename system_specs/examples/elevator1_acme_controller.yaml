# Bring your own FMU: Elevator 1 with a vendor's motion controller in place of ours.
# The vendor FMU (vendor_fmus/acme_motion: plain C, its own names and units: millimetres,
# rpm, torque demand in percent of the nominal torque) replaces `controller` with nothing
# but this file: which of its variables are ours, and how its numbers read in our units.
# A folder of C sources is built by gcc on first use; a vendor's .fmu file works the same.
extends: ../elevator1.yaml
name: elevator1_acme_controller

constants:
  # what the vendor asks at commissioning, from the installation's numbers (the same
  # physics as our controller's feed-forward: elevator_controller.static_torque)
  acme_inertia: "= sheave_inertia + (car_mass + load + cwt_mass + 2 * roping * n_ropes * rope_density * sheave_height) * (sheave_radius / roping) ** 2"
  acme_static_0: "= sheave_radius * (((car_mass + load) * gravity + 0.75 * tc_density * gravity - chain_density * gravity * cwt_position_at_bottom - cwt_mass * gravity) / roping + n_ropes * rope_density * gravity * (beam_offset + cwt_position_at_bottom + cwt_top_offset))"
  acme_static_slope: "= sheave_radius * ((0.5 * tc_density * gravity + 2 * chain_density * gravity) / roping - 2 * n_ropes * rope_density * gravity)"

components:
  controller:
    replace: true                   # none of our controller's parameters apply
    fmu: ../../vendor_fmus/acme_motion
    interval: 0.001
    variables:                      # our name: the vendor's variable
      position: PosFbk              # mm: converted from our m by the declared units
      sheave_speed: MotSpd          # rpm: from our rad/s
      brake_lift: BrkOpen           # Boolean: read as 0 / 1
      torque_ref: {name: TrqDem, unit: N.m, factor: "= torque_max / 100"}   # % of TrqNom
      v_ref: {name: SpdRef, unit: m/s}
      x_ref: {name: PosRef, unit: m}
      velocity_measured: {name: SpdAct, unit: m/s}
      state: State
      start_floor: FloorStart
      target_floor: FloorTarget
      speed: {name: VNom, unit: m/s}
      acceleration: {name: ANom, unit: m/s2}
      jerk: {name: JNom, unit: m/s3}
      sheave_diameter: {name: SheaveDiameter, unit: m}
      static_torque_0: {name: TrqStat0, unit: N.m, factor: "= torque_max / 100"}
      static_torque_slope: {name: TrqStatGrad, unit: N.m/m, factor: "= torque_max / 100"}
    parameters:
      LandingsMm: "0 3000 6000 9000 12000 15000 18000"
      start_floor: 7
      target_floor: 1
      CallTime: 0.5
      speed: "= speed"
      acceleration: "= acceleration"
      jerk: "= jerk"
      sheave_diameter: "= 2 * sheave_radius"
      Roping: "= roping"
      Jeq: "= acme_inertia"
      TrqNom: "= torque_max"
      static_torque_0: "= acme_static_0"
      static_torque_slope: "= acme_static_slope"
      SpdBandwidth: 3.0
      PosGain: 2.0

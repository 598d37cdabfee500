# The thesis' sensitivity study (4.2, Table 5): 18 cases, one change at a time from the
# default run (80 kg, 4 ropes, travelling cable 0.435 kg/m, no chain, the elevator's own
# travel, 33 % balance, 0.5 m/s², 1 m/s), on Elevators 1-4, down and up, three seeds each:
# 432 rides. Common random numbers: seed s of every variant has the same noise, so the
# differences are the cases'; each trend is the mean of its three paired differences,
# judged against their own spread (cosim/studies/report.py).
# Travel variants serve only the bottom and the top landing; 1.6 and 1.75 m/s use motor
# version 2 (same masses and stiffnesses, thesis 4.2.3).
name: thesis_table5
bases:
  E1: ../elevator1.yaml
  E2: ../elevator2.yaml
  E3: ../elevator3.yaml
  E4: ../elevator4.yaml
variants:
  one_at_a_time:
    default: []
    load_315: ["constants.load=315"]
    load_630: ["constants.load=630"]
    ropes_5: ["constants.n_ropes=5"]
    ropes_6: ["constants.n_ropes=6"]
    cable_0.809: ["constants.tc_density=0.809"]
    cable_1.842: ["constants.tc_density=1.842"]
    chain_1.5: ["constants.chain_density=1.5"]
    chain_3: ["constants.chain_density=3.0"]
    travel_35: ["constants.travel=35", "controller.landings=0 35"]
    travel_55: ["constants.travel=55", "controller.landings=0 55"]
    travel_75: ["constants.travel=75", "controller.landings=0 75"]
    balance_40: ["constants.balance=0.4"]
    balance_50: ["constants.balance=0.5"]
    acceleration_0.3: ["constants.acceleration=0.3"]
    speed_0.63: ["constants.speed=0.63"]
    speed_1.6: ["constants.speed=1.6", "constants.motor_version=2"]
    speed_1.75: ["constants.speed=1.75", "constants.motor_version=2"]
directions: [down, up]
seeds: {policy: common, seed: 1, repeats: 3}
measures: [p2p, kinematics, bands]
keep_series: false

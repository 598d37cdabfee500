# Elevator 4 (thesis Table 3): as Elevator 3 but with sliding guide shoes; floor 81 Hz (Table 4).
extends: elevator3.yaml
name: elevator4
components:
  car:
    parameters:
      floor_frequency: 81.0
      shoe_kx: 3.25e5               # (thesis 3.2.1) sliding shoes, as Elevator 2
      shoe_ky: 1.75e5
      shoe_mu: 0.2

# Elevator 2 (thesis Table 3): as Elevator 1 but with sliding guide shoes; floor 96 Hz (Table 4).
# Vertically only the floor differs; laterally the shoes.
extends: elevator1.yaml
name: elevator2
components:
  car:
    parameters:
      floor_frequency: 96.0
      shoe_kx: 3.25e5               # (thesis 3.2.1) sliding shoes: 325 N/mm in x,
      shoe_ky: 1.75e5               #   175 N/mm in y (linear estimates of the lab tests)
      shoe_mu: 0.2                  # (thesis 3.2.1) sliding shoes

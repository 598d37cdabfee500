# Elevator 2 (thesis Table 3): as Elevator 1 but with sliding guide shoes; floor 96 Hz (Table 4).
# The guide shoes arrive with the lateral model; vertically only the floor differs.
extends: elevator1.yaml
name: elevator2
components:
  car: {parameters: {floor_frequency: 96.0}}

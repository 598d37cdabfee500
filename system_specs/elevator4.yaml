# Elevator 4 (thesis Table 3): as Elevator 3 but with sliding guide shoes; floor 81 Hz (Table 4).
extends: elevator3.yaml
name: elevator4
components:
  car: {parameters: {floor_frequency: 81.0}}

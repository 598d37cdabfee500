# Elevator 1 of the thesis (Table 3): 630 kg, roller guide shoes, 18 m travel (+1.1 m pit),
# floor eigenfrequency 87 Hz (Table 4). The default run (4.2): top floor to the 1st, 80 kg.
extends: elevator_base.yaml
name: elevator1

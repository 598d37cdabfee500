# A two-mass oscillator split into two FMUs: the smallest system that shows the master at work.
# Mass a (no direct feedthrough) steps first; b returns the coupling force from a's position.
name: two_mass
description: Two masses on springs, coupled by a spring-damper, as two co-simulation FMUs
components:
  a:
    fmu: ../../tests/fixtures/fmus/osc_mass_a.py   # built on demand into build/
    parameters: {m: 1.0, k: 100.0, x0: 0.1}
  b:
    fmu: ../../tests/fixtures/fmus/osc_mass_b.py
    parameters: {m: 2.0, k: 200.0, kc: 50.0, dc: 1.0}
    interval: 0.002     # b exchanges every 2 ms; a every base step
connections:
  - a.x -> b.x1
  - a.v -> b.v1
  - b.F_c -> a.F_c
experiment:
  stop: 5.0
  step: 0.001
  algorithm: gauss-seidel
  record:
    - {variables: ["a.*"], interval: 0.001}
    - {variables: ["b.*"], interval: 0.01}

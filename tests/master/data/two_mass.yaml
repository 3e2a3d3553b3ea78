# Two masses joined by a spring-damper, split into FMUs like the human-exoskeleton system:
# body a (like the human), the algebraic coupling, body b (like the exoskeleton).
description: two-mass test system
fmus:
  a: ../../fmu_sources/mass
  spring: ../../fmu_sources/spring
  b: ../../fmu_sources/mass
parameters:
  a: {m: 1.0, x0: [0.1, 0.0, -0.05], v0: [0.0, 0.2, 0.0]}
  b: {m: 2.0, x0: [0.0, 0.0, 0.0], v0: [0.0, 0.0, 0.1]}
  spring: {k: 100.0, d: 1.0}
connections:
  - a.x -> spring.x_a
  - a.v -> spring.v_a
  - b.x -> spring.x_b
  - b.v -> spring.v_b
  - spring.F_a -> a.F
  - spring.F_b -> b.F
power_bonds:
  - {force: spring.F_a, velocity: a.v}
  - {force: spring.F_b, velocity: b.v}
start: 0.0
stop: 1.0
step: 1.0e-3
algorithm: {name: jacobi}

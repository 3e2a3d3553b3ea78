description: >-
  Test coupling: a linear spring-damper of zero rest length between two points a and b, an algebraic
  force/velocity coupling like the human-exoskeleton coupling FMU.
mujoco: false
variables:
  - name: k
    causality: parameter
    variability: tunable
    start: 100
    min: 0
    unit: N/m
    description: stiffness
  - name: d
    causality: parameter
    variability: tunable
    start: 1
    min: 0
    unit: N.s/m
    description: damping
  - name: x_a
    causality: input
    start: [0, 0, 0]
    unit: m
    description: position of end a
  - name: v_a
    causality: input
    start: [0, 0, 0]
    unit: m/s
    description: velocity of end a
  - name: x_b
    causality: input
    start: [0, 0, 0]
    unit: m
    description: position of end b
  - name: v_b
    causality: input
    start: [0, 0, 0]
    unit: m/s
    description: velocity of end b
  - name: F_a
    causality: output
    shape: 3
    feedthrough: true
    unit: N
    description: force on end a
  - name: F_b
    causality: output
    shape: 3
    feedthrough: true
    unit: N
    description: force on end b (= -F_a)
  - name: energy
    causality: output
    feedthrough: true
    unit: J
    description: potential energy of the spring
  - name: power
    causality: output
    feedthrough: true
    unit: W
    description: power delivered to both ends, F_a . v_a + F_b . v_b
  - name: port_stiffness
    causality: output
    shape: 6
    unit: "1"
    description: the law per axis for an implicit step (k on x, y, z; no rotation), N/m
  - name: port_damping
    causality: output
    shape: 6
    unit: "1"
    description: the damping per axis for an implicit step (d on x, y, z; no rotation), N s/m

# The actuated reference hauler (gearboxes/a40g-hauler-actuated.yaml, everything but the name and
# the gearbox unchanged) on fast_actuator_9speed.yaml: actuators with tau_p = 1 ms, no fill and a
# constant mu, the limit of docs/model.md §19. For the test that the actuated min T reaches the
# torque-controlled one in that limit on a file the bundled gearboxes are not (issue 32, item 3).
format: atshift-powertrain/1
name: A40G-class hauler, 9-speed AT with fast ideal actuators (test)
gearbox: fast_actuator_9speed.yaml
engine:
  cylinders: 6
  indicated_efficiency: 0.45
  heating_value: 42.9e6
  inertia: 3.5
  friction: [1.0e-3, 0.15, 90.0]
  fuel_max: 300
  speed_range_rpm: [600, 2100]
  max_torque:
    rpm:    [500,  600,  800,  1000, 1200, 1400, 1600, 1800, 2000, 2100, 2200]
    torque: [1000, 1400, 2000, 2525, 2525, 2500, 2300, 1950, 1600, 1250, 600]
torque_converter:
  pump_inertia: 1.2
  mp1000:
    phi:    [0.0, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.45, 0.5, 0.55, 0.6, 0.65, 0.7, 0.75, 0.8, 0.85, 0.9, 0.95, 1.0, 1.05, 1.1, 1.15, 1.2, 1.25, 1.3]
    torque: [900.0, 940.5, 972.0, 994.5, 1008.0, 1012.5, 1008.0, 994.5, 972.0, 940.5, 900.0, 850.5, 792.0, 724.5, 648.0, 562.5, 468.0, 364.5, 252.0, 130.5, 0.0, -139.5, -288.0, -445.5, -612.0, -787.5, -972.0]
  torque_ratio:
    phi: [0.0, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.45, 0.5, 0.55, 0.6, 0.65, 0.7, 0.75, 0.8, 0.85, 0.9, 0.95, 1.0, 1.05, 1.1, 1.15, 1.2, 1.25, 1.3]
    xi:  [2.1, 2.0353, 1.9706, 1.9059, 1.8412, 1.7765, 1.7118, 1.6471, 1.5824, 1.5176, 1.4529, 1.3882, 1.3235, 1.2589, 1.1944, 1.1308, 1.0714, 1.0269, 1.0067, 1.0014, 1.0003, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0]
driveline:
  final_drive: 20.0
  shaft_stiffness: 1.2e6
  shaft_damping: 2.0e4
vehicle:
  mass: 70000
  wheel_radius: 0.85
  wheel_inertia: 1500
  frontal_area: 11.0
  drag_coefficient: 0.7
  rolling_resistance: 0.03
  air_density: 1.2
  gravity: 9.81
scenarios:
  - {shift: [1, 2], speed_kmh: 6}
  - {shift: [4, 5], speed_kmh: 15}

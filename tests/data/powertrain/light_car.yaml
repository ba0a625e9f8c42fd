# A light passenger car on the ZF 8HP70 box, for tests whose point is scale: its shifts last
# tens of milliseconds where the hauler's last tenths of a second, so limits or guesses tuned
# to the hauler show up here. Round values of the class (a 2 l four-cylinder engine, a 1.5 t
# car); not a calibrated vehicle.
format: atshift-powertrain/1
name: light car (test), ZF 8HP70
gearbox: ../../../gearboxes/zf-8hp70.yaml
engine:
  cylinders: 4
  indicated_efficiency: 0.38
  heating_value: 43.0e6
  inertia: 0.15
  friction: [2.0e-5, 0.02, 12.0]
  fuel_max: 60
  speed_range_rpm: [700, 6500]
  max_torque:
    rpm:    [600, 700, 1000, 1500, 2000, 3000, 4000, 5000, 6000, 6500, 7000]
    torque: [120, 150, 220,  300,  350,  350,  350,  330,  290,  250,  150]
torque_converter:
  pump_inertia: 0.05
  mp1000:
    phi:    [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.85, 0.9, 0.95, 1.0, 1.05, 1.1, 1.2, 1.3]
    torque: [60.0, 61.0, 61.5, 61.0, 59.5, 56.5, 51.5, 44.0, 32.0, 24.0, 16.0, 8.0, 0.0, -8.5, -17.5, -37.0, -58.0]
  torque_ratio:
    phi: [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.85, 0.9, 0.95, 1.0, 1.05, 1.1, 1.2, 1.3]
    xi:  [2.0, 1.89, 1.78, 1.67, 1.56, 1.45, 1.34, 1.23, 1.12, 1.05, 1.01, 1.002, 1.0, 1.0, 1.0, 1.0, 1.0]
driveline:
  final_drive: 3.2
  shaft_stiffness: 1.5e4
  shaft_damping: 150
vehicle:
  mass: 1500
  wheel_radius: 0.32
  wheel_inertia: 4.0
  frontal_area: 2.3
  drag_coefficient: 0.3
  rolling_resistance: 0.012
  air_density: 1.2
  gravity: 9.81
scenarios:
  - {shift: [1, 2], speed_kmh: 20}

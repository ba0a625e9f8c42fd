# The nine-speed box of nezhadali2015-9speed-actuated.yaml (the same bodies, gearsets, gears and
# capacities) with fast, ideal actuators: the limit of docs/model.md §19 (tau_p -> 0, no fill,
# constant mu), in which the actuated min T must approach the torque-controlled one. For the test
# that the actuated phases' duration bounds follow the shift, not the grid (issue 32, item 3):
# with tau_p = 1 ms, 4 substeps on the inertia phase's 50 intervals resolve only 0.2 s, below
# the torque-controlled 1-2's 0.231 s.
#  - tau_p = 1 ms, fill_time 0, mu = 0.14 at every slip (a constant table);
#  - every pack: 12 friction surfaces at r_m = 0.16 m, p_ret = 1.5 bar, p_max = 17.5 bar;
#  - piston areas from the capacities, A = capacity / (mu·n·r_m·(p_max - p_ret)) =
#    capacity / 430080 N·m/m², to six digits, so that C(p_max, 0) = capacity within 1e-6.
# Not a real transmission's values (no pack fills in 0 s); a test file.
format: atshift-gearbox/1
name: Nine-speed heavy-duty AT (Nezhadali and Eriksson 2015), fast ideal actuators (test)
input: turbine
output: C5
bodies:
  turbine: 0.90   # torque-converter turbine and input shaft (J_tc,t)
  S1: 0.05        # J1
  R1C2R3: 0.30    # J2
  C1S2: 0.15      # J3
  R2C3R4: 0.25    # J4
  C4R5: 0.35      # J5
  S3S4: 0.10      # J6 without the turbine
  C5: 0.60        # J7, output shaft lumped in
  S5: 0.08        # J8
gearsets:
  P1: {sun: S1,   ring: R1C2R3, carrier: C1S2,   sun_radius: 0.072, ring_radius: 0.160}
  P2: {sun: C1S2, ring: R2C3R4, carrier: R1C2R3, sun_radius: 0.080, ring_radius: 0.160}
  P3: {sun: S3S4, ring: R1C2R3, carrier: R2C3R4, sun_radius: 0.088, ring_radius: 0.160}
  P4: {sun: S3S4, ring: R2C3R4, carrier: C4R5,   sun_radius: 0.096, ring_radius: 0.160}
  P5: {sun: S5,   ring: C4R5,   carrier: C5,     sun_radius: 0.072, ring_radius: 0.160}
shift_elements:
  K1:
    clutch: [turbine, S3S4]
    capacity: 8000
    actuator: {piston_area: 0.0186012, friction_surfaces: 12, mean_radius: 0.16,
               return_spring_pressure: 1.5e5, max_pressure: 1.75e6, time_constant: 0.001, fill_time: 0.0,
               friction: {slip_rad_s: [0, 1500], mu: [0.14, 0.14]}}
  K2:
    clutch: [turbine, C1S2]
    capacity: 8000
    actuator: {piston_area: 0.0186012, friction_surfaces: 12, mean_radius: 0.16,
               return_spring_pressure: 1.5e5, max_pressure: 1.75e6, time_constant: 0.001, fill_time: 0.0,
               friction: {slip_rad_s: [0, 1500], mu: [0.14, 0.14]}}
  K3:
    clutch: [S5, C5]
    capacity: 8000
    actuator: {piston_area: 0.0186012, friction_surfaces: 12, mean_radius: 0.16,
               return_spring_pressure: 1.5e5, max_pressure: 1.75e6, time_constant: 0.001, fill_time: 0.0,
               friction: {slip_rad_s: [0, 1500], mu: [0.14, 0.14]}}
  B1:
    brake: C1S2
    capacity: 12000
    actuator: {piston_area: 0.0279018, friction_surfaces: 12, mean_radius: 0.16,
               return_spring_pressure: 1.5e5, max_pressure: 1.75e6, time_constant: 0.001, fill_time: 0.0,
               friction: {slip_rad_s: [0, 1500], mu: [0.14, 0.14]}}
  B2:
    brake: S1
    capacity: 12000
    actuator: {piston_area: 0.0279018, friction_surfaces: 12, mean_radius: 0.16,
               return_spring_pressure: 1.5e5, max_pressure: 1.75e6, time_constant: 0.001, fill_time: 0.0,
               friction: {slip_rad_s: [0, 1500], mu: [0.14, 0.14]}}
  B3:
    brake: R1C2R3
    capacity: 12000
    actuator: {piston_area: 0.0279018, friction_surfaces: 12, mean_radius: 0.16,
               return_spring_pressure: 1.5e5, max_pressure: 1.75e6, time_constant: 0.001, fill_time: 0.0,
               friction: {slip_rad_s: [0, 1500], mu: [0.14, 0.14]}}
  B4:
    brake: R2C3R4
    capacity: 12000
    actuator: {piston_area: 0.0279018, friction_surfaces: 12, mean_radius: 0.16,
               return_spring_pressure: 1.5e5, max_pressure: 1.75e6, time_constant: 0.001, fill_time: 0.0,
               friction: {slip_rad_s: [0, 1500], mu: [0.14, 0.14]}}
  B5:
    brake: S5
    capacity: 12000
    actuator: {piston_area: 0.0279018, friction_surfaces: 12, mean_radius: 0.16,
               return_spring_pressure: 1.5e5, max_pressure: 1.75e6, time_constant: 0.001, fill_time: 0.0,
               friction: {slip_rad_s: [0, 1500], mu: [0.14, 0.14]}}
gears:
  "1": [K1, B4, B5]
  "2": [K1, K3, B4]
  "3": [K1, B3, B5]
  "4": [K1, K3, B3]
  "5": [K1, K3, B1]
  "6": [K1, K3, B2]
  "7": [K1, K2, K3]
  "8": [K2, B2, B5]
  "9": [K2, K3, B2]

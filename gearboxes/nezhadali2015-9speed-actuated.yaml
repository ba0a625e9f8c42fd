# Nine-speed heavy-duty automatic transmission of Nezhadali & Eriksson (IFAC 2015),
# five simple planetary sets, three clutches, five brakes. Topology as in the paper's
# Figures 3 and 5 and matrices K, kappa; gear table corrected (docs/model.md §21, erratum 1).
# Inertias and radii are reference values for an A40G-class hauler (not published).
#
# Actuators (this file only; bodies, gearsets, gears and capacities are those of
# nezhadali2015-9speed.yaml, unchanged). Every shift element has the hydraulic actuator of a
# wet multi-plate pack (docs/formats.md §2.4, docs/model.md §19). The per-element values are
# NOT manufacturer data (the paper has no actuators): they are choices typical of a
# heavy-duty planetary AT of the A40G class, made to reproduce the capacities above.
#  - Pressures: p_max = 1.8 MPa for every element (heavy-duty ATs run about 1.6-2.0 MPa);
#    return springs p_ret = 1.5 bar on the rotating clutches K1-K3, 1.0 bar on the
#    housing-mounted brakes B1-B5.
#  - Packs: K1 and K2 16 friction surfaces at a mean radius of 0.15 m, K3 14 at 0.16 m; the
#    brakes, larger in diameter on the housing, 16 at 0.18 m.
#  - Piston area, derived, not chosen: A = capacity / (mu(0)·n·r_m·(p_max - p_ret)), rounded
#    to four significant digits, so that C(p_max, 0) = mu(0)·n·r_m·A·(p_max - p_ret) agrees
#    with capacity within 0.03 %; 0.0184-0.0223 m², within the 0.01-0.04 m² of heavy-duty
#    pistons.
#  - Pressure lag (solenoid valve, feed and piston chamber as one first-order lag): tau_p =
#    35 ms on the clutches, 40 ms on the brakes. Fill times 150 ms (clutches) and 200 ms
#    (brakes): heavy-duty packs have larger piston volumes than a car's (100-250 ms class).
#    The fill phase (the piston strokes against its return spring until the plates touch, with
#    the torque capacity near zero at its end) is the one described for the clutch-to-clutch
#    shifts of an eight-speed AT by W. Guo, Y. Liu, J. Zhang, X. Xu, "Dynamic analysis and
#    control of the clutch filling process in clutch-to-clutch transmissions", Mathematical
#    Problems in Engineering 2014, 293637, doi 10.1155/2014/293637; the times here are chosen
#    for the class, not taken from that paper.
#  - Friction: one table for every element, a paper-based lining in transmission fluid,
#    rising with slip, the positive mu-v slope wet clutches need for controllability and
#    against shudder: P. Strobl, T. Schneider, K. Voelkel, K. Stahl, "Influence of the steel
#    plate on the friction behavior of automotive wet disk clutches", Forschung im
#    Ingenieurwesen 87:541-554 (2023), doi 10.1007/s10010-023-00669-4 (the clutch "requires a
#    positive slope of the CoF over sliding speed"; organic linings have a low CoF at low and a
#    high one at high sliding speeds); and Ingram, Spikes, Noles, Watts,
#    "Frictional properties of automatic transmission fluids: Part I - measurement of
#    friction-sliding speed behavior", Tribology Transactions 54(1):145-153 (2011),
#    doi 10.1080/10402004.2010.531888 (wet-clutch friction must be high over the whole
#    sliding-speed range and increase with sliding speed).
#    Values: static mu(0) = 0.110, 0.131 at 100 rad/s (16 m/s at r_m = 0.16 m), 0.1405 at
#    1500 rad/s; sampled from 0.110 + 0.026·(1 - exp(-v/60)) + 3e-6·v (v in rad/s) and rounded
#    to four decimals. The natural cubic spline through the table rises monotonically from
#    0.110 to 0.1405 (checked on a fine grid: no overshoot, no wiggle).
#  - Slip range: the slip speeds of the open elements, from the gear kinematics (exact
#    rational arithmetic on the set ratios), at 2200 rpm at the turbine (230 rad/s, the end of
#    the engine's full-load table): the fastest is B2 in 1st and 2nd, 943 rad/s (S1 then
#    spins at 4.09 times the input), then K2 611 rad/s (1st, 2nd), B5 421 rad/s (9th),
#    B4 386 rad/s (8th, 9th); every other element stays below 400 rad/s. The table, to
#    1500 rad/s, covers turbine speeds up to 3500 rpm, a margin for converter overrun and
#    flare. Within a two-degree-of-freedom inertia phase the slips lie between those of the
#    two gears; skip shifts with three or four degrees of freedom were not bounded.
format: atshift-gearbox/1
name: Nine-speed heavy-duty AT (Nezhadali and Eriksson 2015), with actuators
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
    actuator: {piston_area: 0.01837, friction_surfaces: 16, mean_radius: 0.15,
               return_spring_pressure: 1.5e5, max_pressure: 1.8e6, time_constant: 0.035, fill_time: 0.15,
               friction: {slip_rad_s: [0, 5, 15, 40, 100, 250, 500, 1000, 1500],
                          mu: [0.1100, 0.1121, 0.1158, 0.1228, 0.1314, 0.1363, 0.1375, 0.1390, 0.1405]}}
  K2:
    clutch: [turbine, C1S2]
    capacity: 8000
    actuator: {piston_area: 0.01837, friction_surfaces: 16, mean_radius: 0.15,
               return_spring_pressure: 1.5e5, max_pressure: 1.8e6, time_constant: 0.035, fill_time: 0.15,
               friction: {slip_rad_s: [0, 5, 15, 40, 100, 250, 500, 1000, 1500],
                          mu: [0.1100, 0.1121, 0.1158, 0.1228, 0.1314, 0.1363, 0.1375, 0.1390, 0.1405]}}
  K3:
    clutch: [S5, C5]
    capacity: 8000
    actuator: {piston_area: 0.01968, friction_surfaces: 14, mean_radius: 0.16,
               return_spring_pressure: 1.5e5, max_pressure: 1.8e6, time_constant: 0.035, fill_time: 0.15,
               friction: {slip_rad_s: [0, 5, 15, 40, 100, 250, 500, 1000, 1500],
                          mu: [0.1100, 0.1121, 0.1158, 0.1228, 0.1314, 0.1363, 0.1375, 0.1390, 0.1405]}}
  B1:
    brake: C1S2
    capacity: 12000
    actuator: {piston_area: 0.02228, friction_surfaces: 16, mean_radius: 0.18,
               return_spring_pressure: 1.0e5, max_pressure: 1.8e6, time_constant: 0.04, fill_time: 0.2,
               friction: {slip_rad_s: [0, 5, 15, 40, 100, 250, 500, 1000, 1500],
                          mu: [0.1100, 0.1121, 0.1158, 0.1228, 0.1314, 0.1363, 0.1375, 0.1390, 0.1405]}}
  B2:
    brake: S1
    capacity: 12000
    actuator: {piston_area: 0.02228, friction_surfaces: 16, mean_radius: 0.18,
               return_spring_pressure: 1.0e5, max_pressure: 1.8e6, time_constant: 0.04, fill_time: 0.2,
               friction: {slip_rad_s: [0, 5, 15, 40, 100, 250, 500, 1000, 1500],
                          mu: [0.1100, 0.1121, 0.1158, 0.1228, 0.1314, 0.1363, 0.1375, 0.1390, 0.1405]}}
  B3:
    brake: R1C2R3
    capacity: 12000
    actuator: {piston_area: 0.02228, friction_surfaces: 16, mean_radius: 0.18,
               return_spring_pressure: 1.0e5, max_pressure: 1.8e6, time_constant: 0.04, fill_time: 0.2,
               friction: {slip_rad_s: [0, 5, 15, 40, 100, 250, 500, 1000, 1500],
                          mu: [0.1100, 0.1121, 0.1158, 0.1228, 0.1314, 0.1363, 0.1375, 0.1390, 0.1405]}}
  B4:
    brake: R2C3R4
    capacity: 12000
    actuator: {piston_area: 0.02228, friction_surfaces: 16, mean_radius: 0.18,
               return_spring_pressure: 1.0e5, max_pressure: 1.8e6, time_constant: 0.04, fill_time: 0.2,
               friction: {slip_rad_s: [0, 5, 15, 40, 100, 250, 500, 1000, 1500],
                          mu: [0.1100, 0.1121, 0.1158, 0.1228, 0.1314, 0.1363, 0.1375, 0.1390, 0.1405]}}
  B5:
    brake: S5
    capacity: 12000
    actuator: {piston_area: 0.02228, friction_surfaces: 16, mean_radius: 0.18,
               return_spring_pressure: 1.0e5, max_pressure: 1.8e6, time_constant: 0.04, fill_time: 0.2,
               friction: {slip_rad_s: [0, 5, 15, 40, 100, 250, 500, 1000, 1500],
                          mu: [0.1100, 0.1121, 0.1158, 0.1228, 0.1314, 0.1363, 0.1375, 0.1390, 0.1405]}}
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

# ZF 8HP70, 2008 pilot series (first fitted to the BMW 760Li, F01): eight forward gears
# and one reverse from four simple planetary sets, two brakes (A, B) and three clutches
# (C, D, E); three elements are engaged in every gear.
#
# Sources (published):
#  - Tooth counts and ratios: Wikipedia, "ZF 8HP transmission", table "Gear Ratio
#    Analysis" (planetary gearset teeth S1/R1 48/96, S2/R2 48/96, S3/R3 69/111,
#    S4/R4 23/85; ratios to four decimals R -3.2968, 4.6957, 3.1304, 2.1039, 1.6667,
#    1.2845, 1.0000, 0.8392, 0.6667), as stored at
#    https://www.wikiwand.com/en/articles/ZF_8HP_transmission
#    (three-decimal ratios in the same article at https://wikizero.org/wiki/en/ZF_8HP).
#  - Power flow, shaft connections and gear table (1 ABC, 2 ABE, 3 BCE, 4 BDE, 5 BCD,
#    6 CDE, 7 ACD, 8 ADE, R ABD): "Functional Description - Planetary Gear Components"
#    in the 8HP75 service information (same gearset concept), e.g. "Turbine shaft ->
#    clutch C -> sun gear 4", "crown gear 2 -> clutch E -> sun gear 4", "clutch D connects
#    epicyclic gear train 3 to epicyclic gear train 4", at https://lemon.leoquadpod.com/Jeep/
#    2021/Gladiator%20Mojave%2C%20Part%20Time%20T%2FCase%20Control%2C%20Standard%20Trans/
#    Repair%20and%20Diagnosis/External%20Pages/Different%20variant%2Ftrim/Section%202%20
#    %288HP75%20Automatic%20Transmission%20%28Service%20Information%29%29/Description%20And%20
#    Operation/Transmission%20Assembly%20-%208HP75/Functional%20Description%20-%20Planetary
#    %20Gear%20Components/
#  With these connections every gear reproduces the published four-decimal ratio exactly
#  (checked with exact rational arithmetic, see tests/data/published_ratios.yaml).
#
# Shafts: input = carrier 2; suns 1 and 2 on one shaft (brake A); ring 1 (brake B);
# carrier 1 = ring 4; ring 2 = sun 3; ring 3 = sun 4 (clutch C from the input, clutch E
# from ring 2/sun 3); carrier 3 (clutch D to the output); carrier 4 = output.
#
# Inertias and capacities are NOT published: they are reference values. Inertias are
# plausible for a 700 N·m passenger-car box; capacities are about twice the steady
# holding torque of each element at 700 N·m turbine torque (margin for converter torque
# multiplication at launch).
#
# Actuators (this file only; bodies, gearsets, gears and capacities are those of
# zf-8hp70.yaml, unchanged). Every shift element has the hydraulic actuator of a wet
# multi-plate pack (docs/formats.md §2.4, docs/model.md §19). The per-element values are NOT
# ZF data: they are choices typical of a passenger-car planetary AT, made to reproduce the
# reference capacities above.
#  - Pressures: p_max = 2.0 MPa for every element (passenger-car ATs apply their clutches at
#    about 1.5-2.0 MPa; the top of the range for this 700 N·m box); return springs
#    p_ret = 1.0 bar on the brakes A and B, 1.5 bar on the rotating clutches C, D and E.
#  - Packs: brake A 10 friction surfaces at a mean radius of 0.11 m, brake B (ring 1, the
#    largest reaction, 3700 N·m) 12 at 0.12 m; clutch C 10 at 0.085 m, D 12 at 0.10 m,
#    E 10 at 0.09 m.
#  - Piston area, derived, not chosen: A = capacity / (mu(0)·n·r_m·(p_max - p_ret)), rounded
#    to four significant digits, so that C(p_max, 0) = mu(0)·n·r_m·A·(p_max - p_ret) agrees
#    with capacity within 0.03 %; 0.0077-0.0118 m², within the 0.003-0.012 m² of car pistons.
#  - Pressure lag (solenoid valve, feed and piston chamber as one first-order lag): tau_p =
#    20 ms on the clutches, 25 ms on the brakes (15-30 ms class). Fill times 80 ms (C, E),
#    90 ms (D), 100 ms (A) and 120 ms (B, the largest piston) in the 60-120 ms of car clutches.
#    The fill phase (the piston strokes against its return spring until the plates touch, with
#    the torque capacity near zero at its end) is the one described for the clutch-to-clutch
#    shifts of an eight-speed AT by W. Guo, Y. Liu, J. Zhang, X. Xu, "Dynamic analysis and
#    control of the clutch filling process in clutch-to-clutch transmissions", Mathematical
#    Problems in Engineering 2014, 293637, doi 10.1155/2014/293637; the times here are chosen
#    for the class, not taken from that paper.
#  - Friction: one table for every element, a paper-based lining in ATF,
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
#    Values: static mu(0) = 0.115, 0.133 at 100 rad/s (10 m/s at r_m = 0.10 m), 0.145 at
#    2500 rad/s; sampled from 0.115 + 0.025·(1 - exp(-v/80)) + 2e-6·v (v in rad/s) and rounded
#    to four decimals. The natural cubic spline through the table rises monotonically from
#    0.115 to 0.145 (checked on a fine grid: no overshoot, no wiggle).
#  - Slip range: the slip speeds of the open elements, from the gear kinematics (exact
#    rational arithmetic on the tooth counts), at 7000 rpm at the turbine (733 rad/s, the top
#    of the N55's speed range in passenger-car-8hp70.yaml): forward, the fastest is B in 8th,
#    1649 rad/s (ring 1 at 2.25 times the input), then A in 5th, 1580 rad/s, B in 7th
#    1367 rad/s, D in 2nd 865 rad/s; in reverse E 2144 rad/s and C 1777 rad/s (7000 rpm in
#    reverse is a bound, not a use). The table, to 2500 rad/s, covers all of them. Within a
#    two-degree-of-freedom inertia phase the slips lie between those of the two gears; shifts
#    with more degrees of freedom were not bounded.
format: atshift-gearbox/1
name: ZF 8HP70 (2008 pilot series), with actuators
input: turbine
output: C4
bodies:
  turbine: 0.060   # turbine, input shaft and carrier 2
  S1S2: 0.004      # common sun of sets 1 and 2
  R1: 0.010        # ring 1 (brake B)
  C1R4: 0.020      # carrier 1 and ring 4
  R2S3: 0.012      # ring 2 and sun 3
  R3S4: 0.015      # ring 3 and sun 4 (drum of clutches C and E)
  C3: 0.008        # carrier 3 (clutch D)
  C4: 0.030        # carrier 4 with the output shaft
gearsets:
  P1: {sun: S1S2, ring: R1,   carrier: C1R4,    teeth: {sun: 48, ring: 96}}
  P2: {sun: S1S2, ring: R2S3, carrier: turbine, teeth: {sun: 48, ring: 96}}
  P3: {sun: R2S3, ring: R3S4, carrier: C3,      teeth: {sun: 69, ring: 111}}
  P4: {sun: R3S4, ring: C1R4, carrier: C4,      teeth: {sun: 23, ring: 85}}
shift_elements:
  A:
    brake: S1S2
    capacity: 2300
    actuator: {piston_area: 0.009569, friction_surfaces: 10, mean_radius: 0.11,
               return_spring_pressure: 1.0e5, max_pressure: 2.0e6, time_constant: 0.025, fill_time: 0.1,
               friction: {slip_rad_s: [0, 5, 15, 40, 100, 250, 600, 1400, 2500],
                          mu: [0.1150, 0.1165, 0.1193, 0.1249, 0.1330, 0.1394, 0.1412, 0.1428, 0.1450]}}
  B:
    brake: R1
    capacity: 3700
    actuator: {piston_area: 0.01176, friction_surfaces: 12, mean_radius: 0.12,
               return_spring_pressure: 1.0e5, max_pressure: 2.0e6, time_constant: 0.025, fill_time: 0.12,
               friction: {slip_rad_s: [0, 5, 15, 40, 100, 250, 600, 1400, 2500],
                          mu: [0.1150, 0.1165, 0.1193, 0.1249, 0.1330, 0.1394, 0.1412, 0.1428, 0.1450]}}
  C:
    clutch: [turbine, R3S4]
    capacity: 1400
    actuator: {piston_area: 0.007742, friction_surfaces: 10, mean_radius: 0.085,
               return_spring_pressure: 1.5e5, max_pressure: 2.0e6, time_constant: 0.02, fill_time: 0.08,
               friction: {slip_rad_s: [0, 5, 15, 40, 100, 250, 600, 1400, 2500],
                          mu: [0.1150, 0.1165, 0.1193, 0.1249, 0.1330, 0.1394, 0.1412, 0.1428, 0.1450]}}
  D:
    clutch: [C3, C4]
    capacity: 2400
    actuator: {piston_area: 0.009401, friction_surfaces: 12, mean_radius: 0.1,
               return_spring_pressure: 1.5e5, max_pressure: 2.0e6, time_constant: 0.02, fill_time: 0.09,
               friction: {slip_rad_s: [0, 5, 15, 40, 100, 250, 600, 1400, 2500],
                          mu: [0.1150, 0.1165, 0.1193, 0.1249, 0.1330, 0.1394, 0.1412, 0.1428, 0.1450]}}
  E:
    clutch: [R2S3, R3S4]
    capacity: 1500
    actuator: {piston_area: 0.007834, friction_surfaces: 10, mean_radius: 0.09,
               return_spring_pressure: 1.5e5, max_pressure: 2.0e6, time_constant: 0.02, fill_time: 0.08,
               friction: {slip_rad_s: [0, 5, 15, 40, 100, 250, 600, 1400, 2500],
                          mu: [0.1150, 0.1165, 0.1193, 0.1249, 0.1330, 0.1394, 0.1412, 0.1428, 0.1450]}}
gears:
  "1": [A, B, C]   # 108/23      = 4.6957
  "2": [A, B, E]   # 72/23       = 3.1304
  "3": [B, C, E]   # 162/77      = 2.1039
  "4": [B, D, E]   # 5/3         = 1.6667
  "5": [B, C, D]   # 8826/6871   = 1.2845
  "6": [C, D, E]   # 1
  "7": [A, C, D]   # 120/143     = 0.8392
  "8": [A, D, E]   # 2/3         = 0.6667
  R: [A, B, D]     # -1744/529   = -3.2968

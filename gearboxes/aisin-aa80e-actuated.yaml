# Aisin-Toyota AA80E (Aisin TL-80SN), eight-speed longitudinal automatic (Lexus LS 460,
# 2006): a front double-pinion planetary set with its sun fixed to the casing (a constant
# reduction 82/44 on its ring), and a rear Ravigneaux set, four clutches (C1-C4) and two
# brakes (B1, B2); two elements are engaged in every gear.
#
# The Ravigneaux set is modelled as two sets sharing ring and carrier bodies: P2 is the
# small (rear) sun with the short and long pinions to the ring (double_pinion), P3 is the
# large (middle) sun with the long pinion to the ring (simple).
#
# Sources (published):
#  - Tooth counts and ratios: Wikipedia, "Aisin-Toyota 8-speed automatic transmission",
#    table "Gear Ratio Analysis", row TL-80SN / AA 80E/F (550 N·m, 2006): front set
#    ("reversed", i.e. double pinion) S1/R1 38/82; Ravigneaux 30/34 (small sun / large
#    sun) and 34/74 (large sun / ring); ratios to four decimals 4.5970, 2.7241, 1.8636,
#    1.4642, 1.2313, 1.0000, 0.8245, 0.6852, reverse -2.1765 (the table's "R2", with the
#    references) and a second possible reverse -4.0561 (its "R1"), as stored at
#    https://www.wikiwand.com/en/articles/Aisin-Toyota_8-speed_automatic_transmission
#  - Rear set is a Ravigneaux unit with a middle and a rear sun and long and short
#    pinions: "Toyota/Lexus 8-Speed Transmission Is Here!", GEARS magazine, Dec. 2015,
#    https://gearsmagazine.com/magazine/toyotalexus-8-speed-transmission/
#  The reading of the table's Ravigneaux columns (which number is which sun) and the
#  shaft connections below are our reconstruction, checked only against the ratios: all
#  nine gears match the published four decimals with exact rational arithmetic, and so do
#  the table's other reverse (C3 + B2, -4.0561) and all ten ratios of the AB 80E row
#  (38/83, 30/38, 38/78) read the same way.
#  The element names follow Toyota's C1-C4/B1/B2 scheme by function (C1 forward clutch,
#  C2 direct clutch, B2 with the one-way clutch F1 in 1st); they were not checked against
#  a Toyota clutch application chart. Only the production reverse (-2.1765, C4 + B2) is
#  listed as a gear; C3 + B2 would give the table's other reverse, -4.0561.
#
# Shafts: input = front carrier and the drums of C2 and C4; front ring (R1) feeds C1
# (to the small sun) and C3 (to the large sun); the large sun S3 is held by B1 or driven
# by C3/C4; the common carrier C23 is held by B2 or driven by C2; the ring R23 is the
# output.
#
# Inertias and capacities are NOT published: they are reference values. Inertias are
# plausible for a 550 N·m passenger-car box; capacities are about twice the steady
# holding torque of each element at 550 N·m turbine torque (margin for converter torque
# multiplication at launch).
#
# Actuators (this file only; bodies, gearsets, gears and capacities are those of
# aisin-aa80e.yaml, unchanged). Every shift element has the hydraulic actuator of a wet
# multi-plate pack (docs/formats.md §2.4, docs/model.md §19). The per-element values are NOT
# Aisin or Toyota data: they are choices typical of a passenger-car planetary AT, made to
# reproduce the reference capacities above.
#  - Pressures: p_max = 1.9 MPa for every element (passenger-car ATs apply their clutches at
#    about 1.5-2.0 MPa); return springs p_ret = 1.5 bar on the rotating clutches C1-C4,
#    1.0 bar on the brakes B1 and B2.
#  - Packs: C1 12 friction surfaces at a mean radius of 0.095 m, C2 12 at 0.09 m, C3 8 at
#    0.075 m, C4 10 at 0.08 m; brake B1 8 at 0.09 m, brake B2 (the carrier's reaction in
#    1st and reverse, 3500 N·m) 12 at 0.12 m.
#  - Piston area, derived, not chosen: A = capacity / (mu(0)·n·r_m·(p_max - p_ret)), rounded
#    to four significant digits, so that C(p_max, 0) = mu(0)·n·r_m·A·(p_max - p_ret) agrees
#    with capacity within 0.03 %; 0.0058-0.0117 m², within the 0.003-0.012 m² of car pistons.
#  - Pressure lag (solenoid valve, feed and piston chamber as one first-order lag): tau_p =
#    20 ms on the clutches, 25 ms on the brakes (15-30 ms class). Fill times 70 ms (C3),
#    80 ms (C4, B1), 90 ms (C1, C2) and 110 ms (B2, the largest piston), in the 60-120 ms of
#    car clutches.
#    The fill phase (the piston strokes against its return spring until the plates touch, with
#    the torque capacity near zero at its end) is the one described for the clutch-to-clutch
#    shifts of an eight-speed AT by W. Guo, Y. Liu, J. Zhang, X. Xu, "Dynamic analysis and
#    control of the clutch filling process in clutch-to-clutch transmissions", Mathematical
#    Problems in Engineering 2014, 293637, doi 10.1155/2014/293637; the times here are chosen
#    for the class, not taken from that paper.
#  - Friction: one table for every element, a paper-based lining in ATF (the table of
#    zf-8hp70-actuated.yaml),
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
#    Values: static mu(0) = 0.115, 0.133 at 100 rad/s (9 m/s at r_m = 0.09 m), 0.145 at
#    2500 rad/s; sampled from 0.115 + 0.025·(1 - exp(-v/80)) + 2e-6·v (v in rad/s) and rounded
#    to four decimals. The natural cubic spline through the table rises monotonically from
#    0.115 to 0.145 (checked on a fine grid: no overshoot, no wiggle).
#  - Slip range: the slip speeds of the open elements, from the gear kinematics (exact
#    rational arithmetic on the tooth counts), at 7000 rpm at the turbine (733 rad/s, above
#    the redline of the V8 engines of the class): forward, the fastest is C1 in 8th,
#    1170 rad/s (S2 at 2.13 times the input), then C4 in 1st 1080 rad/s and B1 in 5th
#    1033 rad/s; in reverse C1 1224 rad/s. The table, to 2500 rad/s, covers them with a wide
#    margin. Within a two-degree-of-freedom inertia phase the slips lie
#    between those of the two gears; shifts with more degrees of freedom were not bounded.
format: atshift-gearbox/1
name: Aisin-Toyota AA80E (TL-80SN), with actuators
input: turbine
output: R23
bodies:
  turbine: 0.060   # turbine, input shaft, front carrier, drums of C2 and C4
  R1: 0.015        # front ring gear, drum of C1 and C3
  S2: 0.004        # small (rear) sun of the Ravigneaux set, 30 teeth
  S3: 0.008        # large (middle) sun of the Ravigneaux set, 34 teeth (brake B1)
  C23: 0.012       # common Ravigneaux carrier (brake B2)
  R23: 0.030       # Ravigneaux ring gear with the output shaft
gearsets:
  P1: {type: double_pinion, sun: housing, ring: R1, carrier: turbine, teeth: {sun: 38, ring: 82}}
  P2: {type: double_pinion, sun: S2, ring: R23, carrier: C23, teeth: {sun: 30, ring: 74}}
  P3: {sun: S3, ring: R23, carrier: C23, teeth: {sun: 34, ring: 74}}
shift_elements:
  C1:
    clutch: [R1, S2]
    capacity: 2000
    actuator: {piston_area: 0.008717, friction_surfaces: 12, mean_radius: 0.095,
               return_spring_pressure: 1.5e5, max_pressure: 1.9e6, time_constant: 0.02, fill_time: 0.09,
               friction: {slip_rad_s: [0, 5, 15, 40, 100, 250, 600, 1400, 2500],
                          mu: [0.1150, 0.1165, 0.1193, 0.1249, 0.1330, 0.1394, 0.1412, 0.1428, 0.1450]}}
  C2:
    clutch: [turbine, C23]
    capacity: 1600
    actuator: {piston_area: 0.007361, friction_surfaces: 12, mean_radius: 0.09,
               return_spring_pressure: 1.5e5, max_pressure: 1.9e6, time_constant: 0.02, fill_time: 0.09,
               friction: {slip_rad_s: [0, 5, 15, 40, 100, 250, 600, 1400, 2500],
                          mu: [0.1150, 0.1165, 0.1193, 0.1249, 0.1330, 0.1394, 0.1412, 0.1428, 0.1450]}}
  C3:
    clutch: [R1, S3]
    capacity: 700
    actuator: {piston_area: 0.005797, friction_surfaces: 8, mean_radius: 0.075,
               return_spring_pressure: 1.5e5, max_pressure: 1.9e6, time_constant: 0.02, fill_time: 0.07,
               friction: {slip_rad_s: [0, 5, 15, 40, 100, 250, 600, 1400, 2500],
                          mu: [0.1150, 0.1165, 0.1193, 0.1249, 0.1330, 0.1394, 0.1412, 0.1428, 0.1450]}}
  C4:
    clutch: [turbine, S3]
    capacity: 1100
    actuator: {piston_area: 0.006832, friction_surfaces: 10, mean_radius: 0.08,
               return_spring_pressure: 1.5e5, max_pressure: 1.9e6, time_constant: 0.02, fill_time: 0.08,
               friction: {slip_rad_s: [0, 5, 15, 40, 100, 250, 600, 1400, 2500],
                          mu: [0.1150, 0.1165, 0.1193, 0.1249, 0.1330, 0.1394, 0.1412, 0.1428, 0.1450]}}
  B1:
    brake: S3
    capacity: 1000
    actuator: {piston_area: 0.00671, friction_surfaces: 8, mean_radius: 0.09,
               return_spring_pressure: 1.0e5, max_pressure: 1.9e6, time_constant: 0.025, fill_time: 0.08,
               friction: {slip_rad_s: [0, 5, 15, 40, 100, 250, 600, 1400, 2500],
                          mu: [0.1150, 0.1165, 0.1193, 0.1249, 0.1330, 0.1394, 0.1412, 0.1428, 0.1450]}}
  B2:
    brake: C23
    capacity: 3500
    actuator: {piston_area: 0.01174, friction_surfaces: 12, mean_radius: 0.12,
               return_spring_pressure: 1.0e5, max_pressure: 1.9e6, time_constant: 0.025, fill_time: 0.11,
               friction: {slip_rad_s: [0, 5, 15, 40, 100, 250, 600, 1400, 2500],
                          mu: [0.1150, 0.1165, 0.1193, 0.1249, 0.1330, 0.1394, 0.1412, 0.1428, 0.1450]}}
gears:
  "1": [C1, B2]   # 1517/330     = 4.5970
  "2": [C1, B1]   # 12136/4455   = 2.7241
  "3": [C1, C3]   # 41/22        = 1.8636
  "4": [C1, C4]   # 24272/16577  = 1.4642
  "5": [C1, C2]   # 1517/1232    = 1.2313
  "6": [C2, C4]   # 1
  "7": [C2, C3]   # 1517/1840    = 0.8245
  "8": [C2, B1]   # 37/54        = 0.6852
  R: [C4, B2]     # -37/17       = -2.1765

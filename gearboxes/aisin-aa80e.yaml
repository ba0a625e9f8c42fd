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
format: atshift-gearbox/1
name: Aisin-Toyota AA80E (TL-80SN)
input: turbine
output: R23
bodies:
  turbine: 0.060   # turbine, input shaft, front carrier, drums of C2 and C4
  R1: 0.015        # front ring gear, drum of C1 and C3
  S2: 0.004        # small (rear) sun of the Ravigneaux set, 30 teeth
  S3: 0.008        # large (middle) sun of the Ravigneaux set, 34 teeth (brake B1)
  C23: 0.012       # common Ravigneaux carrier (brake B2)
  R23: 0.030       # Ravigneaux ring gear with the output shaft
# Tooth-force limits (tooth_force_limit, docs/formats.md §2.3; imposed by the torque-controlled
# shift problems, dropped by --no-load-limits). Engineering basis, not manufacturer data: a
# planetary set is sized for its largest static load in any forward gear at the transmission's
# rated input, the AA80E's 550 N·m (the Wikipedia table row cited above; "maximum
# torque rated at 550Nm", https://motorfrontier.com/aisin-longitudinal-8-speed-transmission-analysis)
# through a car converter at stall (torque ratio 2.0, as the 8HP70 car's); each set's F there is the tooth force of the KKT system (docs/model.md §3,
# the tangential force at each mesh, all planets together), computed from this file's topology
# with the turbine torque T_t = 1100 N·m and the output at rest under T_f = ratio·T_t; the limit is
# that load times the application factor K_A = 1.25 of ISO 6336-6 / DIN 3990 (uniform driver,
# moderate shocks) for the short peaks of a shift. The sets are given by teeth:
# forces are ring mesh torques in N·m (F·R_ring). Static loads: P1 2050 (gears 1-3), P2 5057
# (1, 2), P3 2060 (2).

gearsets:
  P1: {type: double_pinion, sun: housing, ring: R1, carrier: turbine, teeth: {sun: 38, ring: 82}, tooth_force_limit: 2560}
  P2: {type: double_pinion, sun: S2, ring: R23, carrier: C23, teeth: {sun: 30, ring: 74}, tooth_force_limit: 6320}
  P3: {sun: S3, ring: R23, carrier: C23, teeth: {sun: 34, ring: 74}, tooth_force_limit: 2580}
shift_elements:
  C1: {clutch: [R1, S2],      capacity: 2000}
  C2: {clutch: [turbine, C23], capacity: 1600}
  C3: {clutch: [R1, S3],      capacity: 700}
  C4: {clutch: [turbine, S3], capacity: 1100}
  B1: {brake: S3,             capacity: 1000}
  B2: {brake: C23,            capacity: 3500}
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

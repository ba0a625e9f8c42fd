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
format: atshift-gearbox/1
name: ZF 8HP70 (2008 pilot series)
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
# Tooth-force limits (tooth_force_limit, docs/formats.md §2.3; imposed by the torque-controlled
# shift problems, dropped by --no-load-limits). Engineering basis, not manufacturer data: a
# planetary set is sized for its largest static load in any forward gear at the transmission's
# rated input, the 8HP70's 700 N·m ("torque handling limit of 700 newton metres",
# Wikipedia, "ZF 8HP transmission", http://piglix.com/piglix/TorqueFlite_8_transmission) through a
# converter at stall (torque ratio 2.0, the passenger car's); each set's F there is the tooth force of the KKT system (docs/model.md §3,
# the tangential force at each mesh, all planets together), computed from this file's topology
# with the turbine torque T_t = 1400 N·m and the output at rest under T_f = ratio·T_t; the limit is
# that load times the application factor K_A = 1.25 of ISO 6336-6 / DIN 3990 (uniform driver,
# moderate shocks) for the short peaks of a shift. The sets are given by teeth:
# forces are ring mesh torques in N·m (F·R_ring). Static loads: P1 3449 (gear 1), P2 1545 (3),
# P3 863 (6), P4 5174 (1).

gearsets:
  P1: {sun: S1S2, ring: R1,   carrier: C1R4,    teeth: {sun: 48, ring: 96}, tooth_force_limit: 4300}
  P2: {sun: S1S2, ring: R2S3, carrier: turbine, teeth: {sun: 48, ring: 96}, tooth_force_limit: 1930}
  P3: {sun: R2S3, ring: R3S4, carrier: C3,      teeth: {sun: 69, ring: 111}, tooth_force_limit: 1080}
  P4: {sun: R3S4, ring: C1R4, carrier: C4,      teeth: {sun: 23, ring: 85}, tooth_force_limit: 6470}
shift_elements:
  A: {brake: S1S2,            capacity: 2300}
  B: {brake: R1,              capacity: 3700}
  C: {clutch: [turbine, R3S4], capacity: 1400}
  D: {clutch: [C3, C4],        capacity: 2400}
  E: {clutch: [R2S3, R3S4],    capacity: 1500}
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

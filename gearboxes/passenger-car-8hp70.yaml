# A large passenger sedan on the ZF 8HP70 (zf-8hp70.yaml): a 3.0 l turbocharged straight six
# of 450 N·m in a car of about 1.95 t with its driver, the class of the BMW 740i (F01 from
# model year 2013: N55 engine, eight-speed automatic) or the Jaguar XJ 3.0 V6 supercharged.
# Values typical of the class, NOT a calibrated vehicle. Each group below says where its
# numbers come from; "estimate" marks a value chosen for the class, with what it was derived
# from. The model has no lock-up clutch: the converter slips in every gear (4 % at 100 km/h
# in 8th), where the real car locks it up.
#
# The class and the box:
#  - "In the 8HP70 version, it has a torque handling limit of 700 newton metres" (Wikipedia,
#    "ZF 8HP transmission", as stored at http://piglix.com/piglix/TorqueFlite_8_transmission).
#  - ZF's eight-speed came first "für Motoren ab rund 450 Nm Drehmoment, also für Benziner und
#    Diesel mit sechs Zylindern und mehr" (auto.de, "Kurztest: Achtgangautomatik auf dem
#    Vormarsch", https://auto.de/magazin/kurztest-achtgangautomatik-auf-dem-vormarsch).
#  - "For the 2013 model year ... the 740i, 750i, and B7 received 8-speed automatic
#    transmissions ... the 740i replaces its twin-turbo N54 with the N55" ("BMW 7 Series
#    (F01) - Powertrain", https://www.liquisearch.com/bmw_7_series_f01/powertrain).
#  - Jaguar XJ: "a new 250kW/450Nm supercharged V6" with "A new 8-speed automatic gearbox"
#    (https://thepost.co.za/motoring/cars/we-cruise-in-jags-sensuous-2013-xj-1382373), "una
#    transmisión automática de ocho marchas firmada por ZF"
#    (http://www.forojaguar.com/foro/viewtopic.php?t=5922).
#  Which 8HP variant each of these cars has is not stated in the sources found; this file
#  puts the class on the 8HP70 of zf-8hp70.yaml.
format: atshift-powertrain/1
name: large sedan, 3.0 l turbo six (450 N·m), ZF 8HP70
gearbox: zf-8hp70.yaml
engine:
  # Torque curve and speed range: the BMW N55 in its 235-240 kW versions, 450 N·m from 1300
  #   to 4500 rpm, 235-240 kW at 5800-6000 rpm, maximum engine speed 7000 rpm, 2979 cm³
  #   (Wikipedia, "BMW N55", https://en.wikipedia.org/wiki/BMW_N55; its model table as stored
  #   at https://wiki-gateway.eudic.net/wikipedia_en/BMW_S55.html). The table holds 450 N·m
  #   on 1700-4250 rpm (440 and 449 N·m at 1300 and 4500 rpm, so that the spline does not
  #   overshoot: its maximum is 450.2 N·m) and follows 240 kW at 5800 and 6000 rpm (395 and
  #   382 N·m). Estimates: the rise below 1300 rpm (340 N·m at 1000 rpm, 220 N·m at the
  #   650 rpm idle), the fall above 6000 rpm (280 N·m at 7000 rpm) and the idle speed.
  cylinders: 6
  # Indicated efficiency (one constant in this model), derived from FEV's energy split quoted
  #   by x-engineer, "Mechanical efficiency and friction mean effective pressure (FMEP)",
  #   https://x-engineer.org/mechanical-efficiency-friction-mean-effective-pressure-fmep/ :
  #   brake output 29 % + mechanical friction 3 % + gas exchange 1 % = 33 % at full load,
  #   20 % + 9 % + 7 % = 36 % at part load; 0.35 lies between the two.
  indicated_efficiency: 0.35
  # Lower heating value of petrol, derived: "~47" MJ/kg gross, and "The difference between the
  #   high and low values is significant, about 8 or 9%" (Wikipedia, "Fuel efficiency",
  #   energy content of fuel, https://www.liquisearch.com/fuel_efficiency/energy_content_of_fuel):
  #   47 / 1.085 = 43.3 MJ/kg.
  heating_value: 43.3e6
  # The crankshaft side without a flywheel (an automatic has a flex plate; the converter is
  #   torque_converter.pump_inertia): "polar moment of inertia of engine ≈ 0.2 [kg/m2] + polar
  #   moment of inertia of flywheel and clutch ≈ 0.5 [kg m2]" (thecartech.com car performance
  #   formulas, as quoted at
  #   https://www.physicsforums.com/threads/equivalent-mass-of-rotating-parts.936039/).
  inertia: 0.20
  # Friction, pumping and auxiliaries together (FMEP as x-engineer defines it, above),
  #   estimate of the class: FMEP = 0.9 + 0.1·(n/1000) + 0.03·(n/1000)² bar on 2.979 l,
  #   T_fr = FMEP·V_d/(4·pi): 23 N·m at idle, 29 N·m at 2000 rpm, 61 N·m at 6000 rpm
  #   (1.0, 1.2 and 2.6 bar).
  friction: [6.5e-5, 0.0226, 21.3]
  # Derived: the highest indicated torque the full-load curve asks for (449 N·m + 47 N·m of
  #   friction near 4500 rpm) over 6·1e-6·0.35·43.3e6/(4·pi) = 7.24 N·m per mg is 68.5 mg.
  #   Check: at lambda 1 that is 1.0 g of air per 0.5 l cylinder, about 0.7 bar of boost; the
  #   N55's "maximum boost pressure is understood to be around 0.61 bar"
  #   (https://australiancar.reviews/bmw-n55-engine-2009-on).
  fuel_max: 69
  speed_range_rpm: [650, 7000]
  max_torque:
    rpm:    [500, 650, 800, 1000, 1150, 1300, 1450, 1700, 2500, 3500, 4250, 4500, 4750,  5000, 5500, 5800, 6000, 6500, 7000, 7200]
    torque: [170, 220, 270, 340,  400,  440,  449,  450,  450,  450,  450,  449,  445.5, 438,  414,  395,  382,  335,  280,  250]
torque_converter:
  # No published converter data of the 8HP was found: every value here is an estimate.
  # Pump inertia (cover, impeller and the oil they carry): estimate.
  pump_inertia: 0.10
  # MP1000: the shape of the generic torque converter of Commission Regulation (EU) 2017/2400,
  #   Annex VI, Appendix 9 (written for heavy-duty vehicles;
  #   https://legislation.gov.uk/eur/2017/2400/annex/VI/appendix/9/paragraph/13/adopted/data.html):
  #   the pump reference torque at the intermediate point (speed ratio 0.6·vs) is 80 % of the
  #   stall value, at the coupling point (0.9·vs) 50 %, and zero at overrun (vs), here vs = 1.
  #   Between these points a smooth monotone curve (a cubic Hermite through them, sampled).
  #   Above phi = 1 the pump torque is negative: it leaves 1 with the slope it has just below
  #   (-6.5·MP1000(0) per unit of phi) and levels off to -1.11·MP1000(0) at phi = 1.3, like the
  #   reference files. Its spline is positive on [0, 1), zero at 1, negative on (1, 1.3].
  # The stall value MP1000(0) = 120 N·m: with the full 450 N·m the converter stalls at
  #   1000·sqrt(450/120) = 1940 rpm, a K-factor of 1000/sqrt(120) = 91 rpm/sqrt(N·m)
  #   (106 rpm/sqrt(lbf·ft)). For comparison, "Most stock passenger vehicles have a stall
  #   speed somewhere around 1,500 RPM" (https://carssimplified.com/torque_converter.php).
  mp1000:
    phi:    [0.0, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.45, 0.5, 0.55, 0.6, 0.65, 0.7, 0.75, 0.8, 0.85, 0.9, 0.95, 1.0, 1.05, 1.1, 1.15, 1.2, 1.25, 1.3]
    torque: [120.0, 119.0, 118.0, 116.8, 115.4, 113.8, 112.1, 110.1, 107.8, 105.3, 102.5, 99.4, 96.0, 93.0, 90.4, 87.0, 81.6, 73.0, 60.0, 35.9, 0.0, -38.1, -71.2, -96.6, -114.4, -126.0, -133.2]
  # Torque ratio: 2.0 at stall, within "a torque ratio of 1.8:1 to 2.5:1 in automotive
  #   applications" (https://engineerfix.com/how-to-pick-the-right-torque-converter); falling
  #   linearly (1.25 per unit of phi) to 1.125 at phi = 0.7, then rounding off (a quintic that
  #   joins with zero slope and curvature) to exactly 1 at the coupling point phi = 0.9, the
  #   regulation's, where "the turbine reaches approximately 90% of the speed of the impeller
  #   and the torque multiplication ceases" (Claytex,
  #   https://www.claytex.com/tech-blog/torque-converters-the-clutches-of-automatic-transmissions/).
  #   The finer phi steps near the coupling point keep the spline within 2e-6 of 1 above it.
  torque_ratio:
    phi: [0.0, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.45, 0.5, 0.55, 0.6, 0.65, 0.7, 0.75, 0.775, 0.8, 0.825, 0.85, 0.875, 0.9, 0.925, 0.95, 1.0, 1.05, 1.1, 1.2, 1.3]
    xi:  [2.0, 1.9375, 1.875, 1.8125, 1.75, 1.6875, 1.625, 1.5625, 1.5, 1.4375, 1.375, 1.3125, 1.25, 1.1875, 1.125, 1.06592, 1.04196, 1.02344, 1.01071, 1.00342, 1.00046, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0]
driveline:
  # Final drive: estimate. No published axle ratio of these cars was found; 3.15 is one of
  #   BMW's rear-axle ratios (among 2.64-4.44 in the E34 table of
  #   http://e34.de/tuning/getriebediff.htm, among 2.81/3.15/3.46/3.91 at
  #   https://www.turnermotorsport.com/p-338769-e60-545i550i-differential-upgrade-custom-options/).
  #   With it 100 km/h in 8th is 1640 rpm at the turbine, and 1st gear reaches about 60 km/h
  #   at 7000 rpm.
  final_drive: 3.15
  # The drive shaft at the wheels (half shafts, propeller shaft and tyres as one spring):
  #   estimate. k puts the shaft mode (the transmission's output side against the vehicle) at
  #   3.7 Hz in 1st gear, 10 Hz in 4th and 15 Hz in 8th; driveline shuffle lies at "torsional
  #   frequencies in the range of 2Hz to 10Hz" ("A low fidelity non linear model of 4WD
  #   torsional stiffness at tip-in/tip-out",
  #   https://paperexplained.cn/articles/paper/detail/139cd2c10592741960221357c966d3b18e9b48a4).
  #   c gives that mode a damping ratio of 0.1 in 1st gear (0.4 in 8th): estimate.
  shaft_stiffness: 1.2e4
  shaft_damping: 100
  # Load limit (docs/formats.md §3.5; dropped by --no-load-limits). Basis: the 8HP70's rated
  #   input torque, 700 N·m ("In the 8HP70 version, it has a torque handling limit of 700 newton
  #   metres", Wikipedia, "ZF 8HP transmission", http://piglix.com/piglix/TorqueFlite_8_transmission),
  #   times this converter's stall torque ratio 2.0, first gear 4.6957 and the final drive 3.15
  #   (20.7 kN·m at the wheels), times the application factor K_A = 1.25 (ISO 6336-6) for a
  #   shift's short peaks: 2.59e4 N·m. The engine's 450 N·m stays well below the rating.
  shaft_torque_limit: 2.59e4
vehicle:
  # Kerb weight of the class plus a driver: BMW 740d (F01) "Minimum Kerbweight 1,875kg"
  #   (BBC TopGear spec, https://beta.cms.topgear.com/car-reviews/bmw/7-series/740d-4dr-auto/spec);
  #   the 2008 7 series "1.900 kg"
  #   (http://novidadesautomotivas.blog.br/2008/07/mais-imagens-e-dados-da-nova-srie-7.html);
  #   Jaguar XJ (X351) 1755-1915 kg (https://totalcar.hu/magazin/hirek/377765).
  mass: 1950
  # Derived from the tyre 245/50 R18 (TopGear spec above): unloaded radius
  #   18·25.4/2 + 0.50·245 = 351 mm; the rolling radius a few per cent less: 0.34 m (estimate).
  wheel_radius: 0.34
  # The two driven wheels, estimate: an 18-inch BMW E90 rim of 15.4 kg is 1.18 kg·m² in
  #   Project Chrono's model (projectchrono/chrono,
  #   src/chrono_models/vehicle/bmw/BMW_E90_RearWheel.cpp), plus about 1 kg·m² for a tyre of
  #   12 kg near 0.3 m: some 2.2 kg·m² per wheel.
  wheel_inertia: 4.5
  # Frontal area, estimate: 0.85 · width · height of a 1.90 m by 1.48 m sedan (height
  #   1,479 mm in the TopGear spec; width 1,902 mm for the BMW 740,
  #   https://us.ok.com/ask/how-long-is-the-bmw-740-in-meters).
  frontal_area: 2.4
  # The Jaguar XJ (X351): "a 0,29-es formatényező" (totalcar.hu above).
  drag_coefficient: 0.29
  # The rolling resistance coefficient of Project Chrono's BMW E90 tyre model
  #   (SetRollingResistanceCoefficient(0.010000) in projectchrono/chrono,
  #   src/chrono_models/vehicle/bmw/BMW_E90_TMeasyTireRear.cpp).
  rolling_resistance: 0.010
  # Standard values.
  air_density: 1.2
  gravity: 9.81
# Shifts of interest at road load (steady ends): 1-2 pulling away, 4-5 in town, and a
# downshift on the motorway; any other direct shift can be asked for with --shift.
scenarios:
  - {shift: [1, 2], speed_kmh: 20}
  - {shift: [4, 5], speed_kmh: 60}
  - {shift: [8, 7], speed_kmh: 100}

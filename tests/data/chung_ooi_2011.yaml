# Chung & Ooi (2011), "Benchmark tests for verifying discrete element modelling
# codes at particle impact level", Granular Matter 13:643-656.
# Parameters as used by public implementations of the tests: the LIGGGHTS-PFM
# inputs (ParticulateFlow/LIGGGHTS-PFM, examples/LIGGGHTS/PFM/tests/contact_models/chung/),
# Kratos (applications/DEMApplication/tests/DEM3D_chung_ooi_tests, Benchmark1..8 in
# python_scripts/DEM_benchmarks_class.py) and YADE's Test1..4.py. Figure values
# ("paper") are the curves Kratos digitised from the paper (paper_data/*.dat).
# Rigid plane: E* = E/(1 - nu^2); we give the plane a material with E = 1e30 Pa.
materials:
  glass:        {E: 4.8e10,  nu: 0.20, rho: 2800}
  limestone:    {E: 2.0e10,  nu: 0.25, rho: 2500}
  al_alloy:     {E: 7.0e10,  nu: 0.30, rho: 2699}   # test 2
  mg_alloy:     {E: 4.0e10,  nu: 0.35, rho: 1800}
  al_oxide:     {E: 3.8e11,  nu: 0.23, rho: 4000}
  cast_iron:    {E: 1.0e11,  nu: 0.25, rho: 7000}
  al_alloy_33:  {E: 7.0e10,  nu: 0.33, rho: 2700}   # tests 4, 6, 7
  steel:        {E: 2.08e11, nu: 0.30, rho: 7850}
  polyethylene: {E: 1.0e9,   nu: 0.40, rho: 1400}
  nylon:        {E: 2.5e9,   nu: 0.40, rho: 1000}
  copper:       {E: 1.2e11,  nu: 0.35, rho: 8900}
test1:  # elastic normal impact of two identical spheres, +-10 m/s, R = 0.01 m
  radius: 0.010
  speed: 10.0
  # Paper figure (Kratos benchmark1_graph2.dat, glass): peak 10.704 kN, contact ends at 40.48 us.
  paper_glass: {max_force: 10704.0, duration: 40.48e-6}
test2:  # elastic normal impact of a sphere on a rigid plane, 0.2 m/s, R = 0.1 m
  radius: 0.10
  speed: 0.2
  # Paper figure (Kratos benchmark2_graph2.dat, Al alloy): peak 11.357 kN, ends at ~727.5 us.
  paper_al_alloy: {max_force: 11357.0, duration: 727.5e-6}
test3:  # normal impact on a rigid plane with restitution e, 3.9 m/s, R = 2.5 mm; expected e_out = e
  radius: 0.0025
  speed: 3.9
  restitution: [0.2, 0.4, 0.6, 0.8, 1.0]
test4:  # oblique impact on a rigid plane, |v| = 3.9 m/s, e = 0.98, mu = 0.092, R = 2.5 mm
  radius: 0.0025
  speed: 3.9
  restitution: 0.98
  friction: 0.092
  # Al oxide, paper figure: [theta_deg, e_t = vt'/vt, omega' rad/s]
  paper_al_oxide:
    - [10, 0.687, -213.0]
    - [15, 0.624, -377.8]
    - [20, 0.616, -510.6]
    - [25, 0.634, -599.4]
    - [30, 0.684, -616.5]
    - [40, 0.781, -544.8]
    - [50, 0.845, -457.0]
    - [60, 0.893, -357.5]
    - [70, 0.932, -246.2]
    - [80, 0.966, -126.3]
test5:  # rigid plane, v_n = 5 m/s, varying v_t, e = 1, mu = 0.3, R = 10 um; sliding: R w'/(mu v_n) = -5
  radius: 1.0e-5
  normal_speed: 5.0
  friction: 0.3
  # Paper figure (Kratos benchmark5_graph2.dat, steel): [x = v_t/(mu v_n), R w'/(mu v_n)]
  paper_steel: [[0.994, -1.250], [2.0, -2.524], [2.988, -3.904], [5.0, -5.007], [10.01, -5.004]]
test6:  # rigid plane, v_n = 0.2 m/s, no v_t, initial spin w0; e = 0.5, mu = 0.4, R = 0.1 m
  radius: 0.10
  normal_speed: 0.2
  restitution: 0.5
  friction: 0.4
  # Gross sliding (R w0 / v_n >= 3.5 mu (1+e)): beta = -(vt' + R w')/(R w0) = x - 1, x = 3.5 mu (1+e) v_n/(R w0)
  sliding_spins: [6.0, 10.0, 21.0]
test7:  # two identical spheres, +-0.2 m/s, spins +w0 and -w0: no slip, w' = w0, vt' = 0
  radius: 0.10
  speed: 0.2
  restitution: 0.5
  friction: 0.4
  spins: [0.175, 1.0, 4.0, 21.0]

<?xml version="1.0"?>
<!-- GENERATED FILE - do not edit. Regenerate with: python -m aircraft.build_ghame
     The point-mass model's Earth (guidance/atmosphere.py): a sphere of radius
     6371000 m, not rotating, GM = g0 R^2 (g0 = 9.80665 m/s2). Use with
     simulation/gravity-model = 0 (standard gravity GM / r^2). -->
<planet name="spherical_fixed">
  <semimajor_axis unit="FT"> 20902230.971128605 </semimajor_axis>
  <semiminor_axis unit="FT"> 20902230.971128605 </semiminor_axis>
  <rotation_rate unit="RAD/SEC"> 0 </rotation_rate>
  <GM unit="FT3/SEC2"> 1.4056946687881038e+16 </GM>
  <J2> 0 </J2>
</planet>

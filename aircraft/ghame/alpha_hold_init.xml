<?xml version="1.0"?>
<!-- GENERATED FILE - do not edit. Regenerate with: python -m aircraft.build_ghame
     Start of scripts/alpha_hold.xml: CADAC GHAME6's trimmed start (Mach 5, 20 km, level,
     heading east from 0 N 0 E), wings level, full fuel. -->
<initialize name="alpha_hold_init">
  <latitude unit="DEG"> 0 </latitude>
  <longitude unit="DEG"> 0 </longitude>
  <altitude unit="M"> 20000 </altitude>
  <vt unit="FT/SEC"> 4840.380577427821 </vt>
  <alpha unit="DEG"> 4.305896 </alpha>
  <beta unit="DEG"> 0 </beta>
  <gamma unit="DEG"> 0 </gamma>
  <phi unit="DEG"> 0 </phi>
  <psi unit="DEG"> 90 </psi>
</initialize>

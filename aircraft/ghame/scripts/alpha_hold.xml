<?xml version="1.0"?>
<!-- GENERATED FILE - do not edit. Regenerate with: python -m aircraft.build_ghame
     The GHAME autopilot (ghame/systems/autopilot.xml) holding alpha in stock JSBSim:
       JSBSim with root <repo>/aircraft and script ghame/scripts/alpha_hold.xml,
     or from Python: FGFDMExec("<repo>/aircraft"), set_aircraft_path("."),
     load_script("ghame/scripts/alpha_hold.xml"), then run() until it returns False.
     Gains: the harness's schedule (w 4 rad/s, zeta
     0.8) at the start, held constant. Alpha command
     4.305896 deg, stepped by 1 deg
     at t = 5 s. -->
<runscript name="GHAME alpha hold">
  <use aircraft="ghame" initialize="alpha_hold_init"/>
  <run start="0" end="15" dt="0.01">
    <!-- set when the script loads, so the initialisation frame (run_ic) already flies the
         autopilot: alpha command, elevator at the feedforward trim -->
    <property value="0.674554"> ghame/throttle-cmd </property>
    <property value="0.07515206244845375"> ghame/ap/alpha-target-rad </property>
    <property value="0.08726646259971647"> ghame/ap/alpha-rate-rps </property>
    <property value="-5.076581924980126"> ghame/ap/de-ff-deg </property>
    <property value="-7970.377804868523"> ghame/ap/k-alpha </property>
    <property value="-1960.3449757897715"> ghame/ap/k-q </property>
    <property value="-12905.070736420692"> ghame/ap/k-i </property>
    <property value="49.2249403195294"> ghame/ap/k-phi </property>
    <property value="20.382555666031514"> ghame/ap/k-p </property>
    <property value="685.4631951853635"> ghame/ap/k-r </property>
    <property value="182.65763877969812"> ghame/ap/k-beta </property>
    <property value="1.0"> ghame/ap/engage </property>
    <event name="alpha step">
      <condition> simulation/sim-time-sec ge 5 </condition>
      <set name="ghame/ap/alpha-target-rad" value="0.09260535496839704"/>
    </event>
  </run>
</runscript>

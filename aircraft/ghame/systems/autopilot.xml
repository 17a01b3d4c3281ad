<?xml version="1.0"?>
<!--
  GENERATED FILE - do not edit. Regenerate with: python -m aircraft.build_ghame
  Attitude autopilot of the GHAME aircraft: alpha tracking with the elevator (trim feedforward,
  PI on alpha, pitch-rate damping, conditional integration), wings level with the aileron and
  zero sideslip with the rudder. The gains are scheduled outside (aircraft/autopilot_design.py,
  once per guidance step) and written to the ghame/ap/k-* properties; the law itself runs here at
  the JSBSim rate. Inputs (defaults in brackets):
    ghame/ap/engage: 1: the autopilot drives fcs/{elevator,aileron,rudder}-cmd-deg; 0 (default): free
    ghame/ap/alpha-target-rad: alpha command of the guidance step, rad
    ghame/ap/alpha-rate-rps: slew rate of the alpha command toward the target, rad/s (<= 0: a step)
    ghame/ap/de-ff-deg: elevator feedforward: nominal trim at the commanded alpha, deg
    ghame/ap/k-alpha: proportional gain on the alpha error, deg/rad
    ghame/ap/k-q: pitch-rate damping gain, deg/(rad/s)
    ghame/ap/k-i: integral gain, deg/(rad s)
    ghame/ap/integral-init-rad-s: integrator state on the initialisation frame (run_ic), rad s
    ghame/ap/k-phi: roll-angle gain, deg/rad
    ghame/ap/k-p: roll-rate gain, deg/(rad/s)
    ghame/ap/k-r: yaw-rate gain, deg/(rad/s)
    ghame/ap/k-beta: sideslip gain, deg/rad
    ghame/ap/departure-alpha-rad: departure limit on |alpha|, rad (<= 0, the default: off)
    ghame/ap/departure-rate-rps: departure limit on |p|, |q|, |r|, rad/s (<= 0, the default: off)
  Outputs: ghame/ap/alpha-cmd-rad (the slewed command), ghame/ap/elevator-deg, ghame/ap/aileron-deg,
  ghame/ap/rudder-deg, written to fcs/*-cmd-deg while engaged, and running statistics the harness
  resets per guidance step: ghame/ap/qbar-max-psf, ghame/ap/elevator-max-deg (previous frame's values),
  ghame/ap/alpha-error-sq-sum (sum over frames of (alpha_target - alpha)^2, rad^2),
  ghame/ap/elevator-stop-count (frames with the elevator at its 20 deg stop),
  ghame/ap/alpha-abs-max-rad and ghame/ap/rate-abs-max-rps (largest |alpha| and |p|, |q|, |r|); and
  ghame/ap/departure-time-s, the first time |alpha| or a body rate exceeded its departure limit
  (0: not yet; reset on the initialisation frame); and the ground-contact latch (a channel that
  runs below 2000 m only): ghame/ap/ground-contact (1: touched),
  ghame/ap/ground-time-s, the time of the first sample (end of a frame) with the CG at or below
  sea level or a force on a belly contact (forces/fbz-gear-lbs: the previous frame's, so a
  contact is dated one frame back), with ghame/ap/ground-h-m and ghame/ap/ground-h-before-m, the
  altitude then and one frame before (for the crossing time).
-->
<system name="GHAME attitude autopilot">
  <property value="0">ghame/ap/engage</property> <!-- 1: the autopilot drives fcs/{elevator,aileron,rudder}-cmd-deg; 0 (default): free -->
  <property value="0">ghame/ap/alpha-target-rad</property> <!-- alpha command of the guidance step, rad -->
  <property value="0">ghame/ap/alpha-rate-rps</property> <!-- slew rate of the alpha command toward the target, rad/s (<= 0: a step) -->
  <property value="0">ghame/ap/de-ff-deg</property> <!-- elevator feedforward: nominal trim at the commanded alpha, deg -->
  <property value="0">ghame/ap/k-alpha</property> <!-- proportional gain on the alpha error, deg/rad -->
  <property value="0">ghame/ap/k-q</property> <!-- pitch-rate damping gain, deg/(rad/s) -->
  <property value="0">ghame/ap/k-i</property> <!-- integral gain, deg/(rad s) -->
  <property value="0">ghame/ap/integral-init-rad-s</property> <!-- integrator state on the initialisation frame (run_ic), rad s -->
  <property value="0">ghame/ap/k-phi</property> <!-- roll-angle gain, deg/rad -->
  <property value="0">ghame/ap/k-p</property> <!-- roll-rate gain, deg/(rad/s) -->
  <property value="0">ghame/ap/k-r</property> <!-- yaw-rate gain, deg/(rad/s) -->
  <property value="0">ghame/ap/k-beta</property> <!-- sideslip gain, deg/rad -->
  <property value="0">ghame/ap/departure-alpha-rad</property> <!-- departure limit on |alpha|, rad (<= 0, the default: off) -->
  <property value="0">ghame/ap/departure-rate-rps</property> <!-- departure limit on |p|, |q|, |r|, rad/s (<= 0, the default: off) -->

  <channel name="Pitch autopilot">
      <fcs_function name="ghame/ap/alpha-cmd-rad">
        <function>
          <ifthen>
            <or> <le> <property>simulation/sim-time-sec</property> <value>0</value> </le> <le> <property>ghame/ap/alpha-rate-rps</property> <value>0</value> </le> </or>
            <property>ghame/ap/alpha-target-rad</property>
            <max> <difference> <property>ghame/ap/alpha-cmd-rad</property> <product> <property>ghame/ap/alpha-rate-rps</property> <property>simulation/dt</property> </product> </difference>
                  <min> <sum> <property>ghame/ap/alpha-cmd-rad</property> <product> <property>ghame/ap/alpha-rate-rps</property> <property>simulation/dt</property> </product> </sum> <property>ghame/ap/alpha-target-rad</property> </min> </max>
          </ifthen>
        </function>
      </fcs_function>
      <summer name="ghame/ap/alpha-error-rad">
        <input>ghame/ap/alpha-cmd-rad</input>
        <input>-aero/alpha-rad</input>
      </summer>
      <fcs_function name="ghame/ap/elevator-deg">
        <function>
          <sum> <property>ghame/ap/de-ff-deg</property>
            <product> <property>ghame/ap/k-alpha</property> <property>ghame/ap/alpha-error-rad</property> </product>
            <product> <value>-1</value> <property>ghame/ap/k-q</property> <property>velocities/q-rad_sec</property>
            </product>
            <product> <property>ghame/ap/k-i</property> <property>ghame/ap/integral-rad-s</property> </product>
          </sum>
        </function>
      </fcs_function>
      <!-- Conditional integration: hold the integral while the command is beyond the stop and
           the error would push it further (sign of K_i times the error = sign of its effect). -->
      <fcs_function name="ghame/ap/integral-rad-s">
        <function>
          <ifthen>
            <le> <property>simulation/sim-time-sec</property> <value>0</value> </le>
            <property>ghame/ap/integral-init-rad-s</property>
            <ifthen>
              <or>
                <and> <lt> <property>ghame/ap/elevator-deg</property> <value>20</value> </lt>
                      <gt> <property>ghame/ap/elevator-deg</property> <value>-20</value> </gt> </and>
                <nq> <gt> <property>ghame/ap/elevator-deg</property> <value>0</value> </gt>
                     <gt> <product> <property>ghame/ap/alpha-error-rad</property> <property>ghame/ap/k-i</property> </product> <value>0</value> </gt>
                </nq>
              </or>
              <sum> <property>ghame/ap/integral-rad-s</property> <product> <property>ghame/ap/alpha-error-rad</property> <property>simulation/dt</property> </product> </sum>
              <property>ghame/ap/integral-rad-s</property>
            </ifthen>
          </ifthen>
        </function>
      </fcs_function>
      <fcs_function name="ghame/ap/elevator-out-deg">
        <function>
          <ifthen> <eq> <property>ghame/ap/engage</property> <value>1</value> </eq> <property>ghame/ap/elevator-deg</property>
            <property>fcs/elevator-cmd-deg</property> </ifthen>
        </function>
        <output>fcs/elevator-cmd-deg</output>
      </fcs_function>
  </channel>

  <channel name="Lateral-directional autopilot">
      <fcs_function name="ghame/ap/aileron-deg">
        <function> <sum> <product> <value>-1</value> <property>ghame/ap/k-phi</property> <property>attitude/phi-rad</property> </product> <product> <value>-1</value> <property>ghame/ap/k-p</property> <property>velocities/p-rad_sec</property> </product> </sum> </function>
      </fcs_function>
      <fcs_function name="ghame/ap/rudder-deg">
        <function> <sum> <product> <property>ghame/ap/k-r</property> <property>velocities/r-rad_sec</property> </product> <product> <property>ghame/ap/k-beta</property> <property>aero/beta-rad</property> </product> </sum> </function>
      </fcs_function>
      <fcs_function name="ghame/ap/aileron-out-deg">
        <function>
          <ifthen> <eq> <property>ghame/ap/engage</property> <value>1</value> </eq> <property>ghame/ap/aileron-deg</property>
            <property>fcs/aileron-cmd-deg</property> </ifthen>
        </function>
        <output>fcs/aileron-cmd-deg</output>
      </fcs_function>
      <fcs_function name="ghame/ap/rudder-out-deg">
        <function>
          <ifthen> <eq> <property>ghame/ap/engage</property> <value>1</value> </eq> <property>ghame/ap/rudder-deg</property>
            <property>fcs/rudder-cmd-deg</property> </ifthen>
        </function>
        <output>fcs/rudder-cmd-deg</output>
      </fcs_function>
  </channel>

  <!-- Statistics of the harness, so that it needs no Python work per frame. -->
  <channel name="Autopilot statistics">
      <fcs_function name="ghame/ap/qbar-max-psf">
        <function> <max> <property>ghame/ap/qbar-max-psf</property> <property>ghame/aero/qbar-psf</property> </max>
        </function>
      </fcs_function>
      <fcs_function name="ghame/ap/elevator-max-deg">
        <function> <max> <property>ghame/ap/elevator-max-deg</property> <abs> <property>fcs/elevator-pos-deg</property> </abs> </max>
        </function>
      </fcs_function>
      <fcs_function name="ghame/ap/alpha-error-sq-sum">
        <function>
          <sum> <property>ghame/ap/alpha-error-sq-sum</property>
                <pow> <difference> <property>ghame/ap/alpha-target-rad</property> <property>aero/alpha-rad</property> </difference>
                      <value>2</value> </pow> </sum>
        </function>
      </fcs_function>
      <fcs_function name="ghame/ap/elevator-stop-count">
        <function>
          <sum> <property>ghame/ap/elevator-stop-count</property>
                <ge> <abs> <property>fcs/elevator-pos-deg</property> </abs> <value>19.999999</value> </ge> </sum>
        </function>
      </fcs_function>
      <fcs_function name="ghame/ap/alpha-abs-max-rad">
        <function> <max> <property>ghame/ap/alpha-abs-max-rad</property> <abs> <property>aero/alpha-rad</property> </abs> </max>
        </function>
      </fcs_function>
      <fcs_function name="ghame/ap/rate-abs-max-rps">
        <function> <max> <property>ghame/ap/rate-abs-max-rps</property> <max> <abs> <property>velocities/p-rad_sec</property> </abs> <abs> <property>velocities/q-rad_sec</property> </abs> <abs> <property>velocities/r-rad_sec</property> </abs> </max> </max> </function>
      </fcs_function>
      <fcs_function name="ghame/ap/departure-time-s">
        <function>
          <ifthen>
            <or> <le> <property>simulation/sim-time-sec</property> <value>0</value> </le> <gt> <property>ghame/ap/departure-time-s</property> <value>0</value> </gt> </or>
            <ifthen> <le> <property>simulation/sim-time-sec</property> <value>0</value> </le> <value>0</value> <property>ghame/ap/departure-time-s</property> </ifthen>
            <ifthen>
              <or>
                <and> <gt> <property>ghame/ap/departure-alpha-rad</property> <value>0</value> </gt>
                      <gt> <abs> <property>aero/alpha-rad</property> </abs> <property>ghame/ap/departure-alpha-rad</property> </gt> </and>
                <and> <gt> <property>ghame/ap/departure-rate-rps</property> <value>0</value> </gt> <gt> <max> <abs> <property>velocities/p-rad_sec</property> </abs> <abs> <property>velocities/q-rad_sec</property> </abs> <abs> <property>velocities/r-rad_sec</property> </abs> </max> <property>ghame/ap/departure-rate-rps</property> </gt> </and>
              </or>
              <property>simulation/sim-time-sec</property>
              <value>0</value>
            </ifthen>
          </ifthen>
        </function>
      </fcs_function>
      <fcs_function name="ghame/ap/ground-check-on">
        <function>
          <or> <le> <property>simulation/sim-time-sec</property> <value>0</value> </le>
               <lt> <property>position/h-sl-meters</property> <value>2000</value> </lt>
          </or>
        </function>
      </fcs_function>
  </channel>
  <channel name="Ground contact" execute="ghame/ap/ground-check-on">
      <fcs_function name="ghame/ap/ground-h-m">
        <function>
          <ifthen> <le> <property>simulation/sim-time-sec</property> <value>0</value> </le> <value>0</value>
            <ifthen> <eq> <property>ghame/ap/ground-contact</property> <value>1</value> </eq> <property>ghame/ap/ground-h-m</property>
              <ifthen> <nq> <property>forces/fbz-gear-lbs</property> <value>0</value> </nq> <property>ghame/ap/h-last-m</property> <ifthen> <le> <property>position/h-sl-meters</property> <value>0</value> </le> <property>position/h-sl-meters</property> <property>ghame/ap/ground-h-m</property> </ifthen> </ifthen>
            </ifthen>
          </ifthen>
        </function>
      </fcs_function>
      <fcs_function name="ghame/ap/ground-h-before-m">
        <function>
          <ifthen> <le> <property>simulation/sim-time-sec</property> <value>0</value> </le> <value>0</value>
            <ifthen> <eq> <property>ghame/ap/ground-contact</property> <value>1</value> </eq> <property>ghame/ap/ground-h-before-m</property>
              <ifthen> <nq> <property>forces/fbz-gear-lbs</property> <value>0</value> </nq> <property>ghame/ap/h-last2-m</property> <ifthen> <le> <property>position/h-sl-meters</property> <value>0</value> </le> <property>ghame/ap/h-last-m</property> <property>ghame/ap/ground-h-before-m</property> </ifthen> </ifthen>
            </ifthen>
          </ifthen>
        </function>
      </fcs_function>
      <fcs_function name="ghame/ap/ground-time-s">
        <function>
          <ifthen> <le> <property>simulation/sim-time-sec</property> <value>0</value> </le> <value>0</value>
            <ifthen> <eq> <property>ghame/ap/ground-contact</property> <value>1</value> </eq> <property>ghame/ap/ground-time-s</property>
              <ifthen> <nq> <property>forces/fbz-gear-lbs</property> <value>0</value> </nq> <difference> <property>simulation/sim-time-sec</property> <property>simulation/dt</property> </difference> <ifthen> <le> <property>position/h-sl-meters</property> <value>0</value> </le> <property>simulation/sim-time-sec</property> <property>ghame/ap/ground-time-s</property> </ifthen> </ifthen>
            </ifthen>
          </ifthen>
        </function>
      </fcs_function>
      <fcs_function name="ghame/ap/ground-contact">
        <function>
          <ifthen> <le> <property>simulation/sim-time-sec</property> <value>0</value> </le> <value>0</value>
            <ifthen> <eq> <property>ghame/ap/ground-contact</property> <value>1</value> </eq> <value>1</value> <or> <nq> <property>forces/fbz-gear-lbs</property> <value>0</value> </nq> <le> <property>position/h-sl-meters</property> <value>0</value> </le> </or> </ifthen>
          </ifthen>
        </function>
      </fcs_function>
      <fcs_function name="ghame/ap/h-last2-m">
        <function> <ifthen> <le> <property>simulation/sim-time-sec</property> <value>0</value> </le> <property>position/h-sl-meters</property> <property>ghame/ap/h-last-m</property> </ifthen> </function>
      </fcs_function>
      <fcs_function name="ghame/ap/h-last-m"> <function> <property>position/h-sl-meters</property> </function> </fcs_function>
  </channel>
</system>

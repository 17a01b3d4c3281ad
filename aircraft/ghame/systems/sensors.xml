<?xml version="1.0"?>
<!--
  GENERATED FILE - do not edit. Regenerate with: python -m aircraft.build_ghame
  Measurement channels of the GHAME aircraft (the harness's (13), SI) and their first-order
  lag at the JSBSim rate: ghame/sensor/<channel> and ghame/sensor/<channel>-lag for h-m, v-mps, gamma-rad, m-kg, ax-mps2, az-mps2, q-pa.
  Input: ghame/sensor/lag-s, the lag time constant, s (<= 0, the default: no lag, and the channels
  are not evaluated: the channel executes only while ghame/sensor/lag-on = 1).
  lag <- lag + (1 - exp(-dt / tau)) (y - lag) every frame; lag = y on the initialisation frame.
  h and V are this frame's; gamma, m, a_x, a_z and q the previous frame's (JSBSim evaluates
  them after the systems), so their lag is one update behind the end of the frame.
-->
<system name="GHAME measurement lag">
  <property value="0">ghame/sensor/lag-s</property>
  <property value="0">ghame/sensor/lag-on</property>
  <channel name="Measurement lag" execute="ghame/sensor/lag-on">
      <fcs_function name="ghame/sensor/lag-gain">
        <function>
          <ifthen> <gt> <property>ghame/sensor/lag-s</property> <value>0</value> </gt> <difference> <value>1</value> <exp> <quotient> <product> <value>-1</value> <property>simulation/dt</property> </product> <property>ghame/sensor/lag-s</property> </quotient> </exp> </difference> <value>1</value> </ifthen>
        </function>
      </fcs_function>
      <fcs_function name="ghame/sensor/h-m"> <function> <property>position/h-sl-meters</property> </function> </fcs_function>
      <fcs_function name="ghame/sensor/h-m-lag">
        <function>
          <ifthen> <or> <le> <property>simulation/sim-time-sec</property> <value>0</value> </le> <le> <property>ghame/sensor/lag-s</property> <value>0</value> </le> </or> <property>ghame/sensor/h-m</property>
            <sum> <property>ghame/sensor/h-m-lag</property> <product> <property>ghame/sensor/lag-gain</property> <difference> <property>ghame/sensor/h-m</property> <property>ghame/sensor/h-m-lag</property> </difference>
            </product> </sum>
          </ifthen>
        </function>
      </fcs_function>
      <fcs_function name="ghame/sensor/v-mps"> <function> <product> <property>velocities/ned-velocity-mag-fps</property> <value>0.3048</value> </product> </function> </fcs_function>
      <fcs_function name="ghame/sensor/v-mps-lag">
        <function>
          <ifthen> <or> <le> <property>simulation/sim-time-sec</property> <value>0</value> </le> <le> <property>ghame/sensor/lag-s</property> <value>0</value> </le> </or> <property>ghame/sensor/v-mps</property>
            <sum> <property>ghame/sensor/v-mps-lag</property> <product> <property>ghame/sensor/lag-gain</property> <difference> <property>ghame/sensor/v-mps</property> <property>ghame/sensor/v-mps-lag</property> </difference>
            </product> </sum>
          </ifthen>
        </function>
      </fcs_function>
      <fcs_function name="ghame/sensor/gamma-rad"> <function> <property>flight-path/gamma-rad</property> </function> </fcs_function>
      <fcs_function name="ghame/sensor/gamma-rad-lag">
        <function>
          <ifthen> <or> <le> <property>simulation/sim-time-sec</property> <value>0</value> </le> <le> <property>ghame/sensor/lag-s</property> <value>0</value> </le> </or> <property>ghame/sensor/gamma-rad</property>
            <sum> <property>ghame/sensor/gamma-rad-lag</property> <product> <property>ghame/sensor/lag-gain</property> <difference> <property>ghame/sensor/gamma-rad</property> <property>ghame/sensor/gamma-rad-lag</property> </difference>
            </product> </sum>
          </ifthen>
        </function>
      </fcs_function>
      <fcs_function name="ghame/sensor/m-kg"> <function> <product> <property>inertia/mass-slugs</property> <value>14.593902937206362</value> </product> </function> </fcs_function>
      <fcs_function name="ghame/sensor/m-kg-lag">
        <function>
          <ifthen> <or> <le> <property>simulation/sim-time-sec</property> <value>0</value> </le> <le> <property>ghame/sensor/lag-s</property> <value>0</value> </le> </or> <property>ghame/sensor/m-kg</property>
            <sum> <property>ghame/sensor/m-kg-lag</property> <product> <property>ghame/sensor/lag-gain</property> <difference> <property>ghame/sensor/m-kg</property> <property>ghame/sensor/m-kg-lag</property> </difference>
            </product> </sum>
          </ifthen>
        </function>
      </fcs_function>
      <fcs_function name="ghame/sensor/ax-mps2"> <function> <quotient> <product> <sum> <property>forces/fbx-aero-lbs</property> <property>forces/fbx-external-lbs</property> </sum> <value>4.4482216152605</value> </product> <property>ghame/sensor/m-kg</property> </quotient> </function> </fcs_function>
      <fcs_function name="ghame/sensor/ax-mps2-lag">
        <function>
          <ifthen> <or> <le> <property>simulation/sim-time-sec</property> <value>0</value> </le> <le> <property>ghame/sensor/lag-s</property> <value>0</value> </le> </or> <property>ghame/sensor/ax-mps2</property>
            <sum> <property>ghame/sensor/ax-mps2-lag</property> <product> <property>ghame/sensor/lag-gain</property> <difference> <property>ghame/sensor/ax-mps2</property> <property>ghame/sensor/ax-mps2-lag</property> </difference>
            </product> </sum>
          </ifthen>
        </function>
      </fcs_function>
      <fcs_function name="ghame/sensor/az-mps2"> <function> <quotient> <product> <sum> <property>forces/fbz-aero-lbs</property> <property>forces/fbz-external-lbs</property> </sum> <value>4.4482216152605</value> </product> <property>ghame/sensor/m-kg</property> </quotient> </function> </fcs_function>
      <fcs_function name="ghame/sensor/az-mps2-lag">
        <function>
          <ifthen> <or> <le> <property>simulation/sim-time-sec</property> <value>0</value> </le> <le> <property>ghame/sensor/lag-s</property> <value>0</value> </le> </or> <property>ghame/sensor/az-mps2</property>
            <sum> <property>ghame/sensor/az-mps2-lag</property> <product> <property>ghame/sensor/lag-gain</property> <difference> <property>ghame/sensor/az-mps2</property> <property>ghame/sensor/az-mps2-lag</property> </difference>
            </product> </sum>
          </ifthen>
        </function>
      </fcs_function>
      <fcs_function name="ghame/sensor/q-pa"> <function> <product> <property>ghame/aero/qbar-psf</property> <value>47.88025898033584</value> </product> </function> </fcs_function>
      <fcs_function name="ghame/sensor/q-pa-lag">
        <function>
          <ifthen> <or> <le> <property>simulation/sim-time-sec</property> <value>0</value> </le> <le> <property>ghame/sensor/lag-s</property> <value>0</value> </le> </or> <property>ghame/sensor/q-pa</property>
            <sum> <property>ghame/sensor/q-pa-lag</property> <product> <property>ghame/sensor/lag-gain</property> <difference> <property>ghame/sensor/q-pa</property> <property>ghame/sensor/q-pa-lag</property> </difference>
            </product> </sum>
          </ifthen>
        </function>
      </fcs_function>
  </channel>
</system>

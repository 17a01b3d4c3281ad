<?xml version="1.0"?>
<!--
  GENERATED FILE - do not edit. Regenerate with: python -m aircraft.build_ghame
  Source: aircraft/decks/ghame6_aero_deck.asc, ghame6_prop_deck.asc (P. H. Zipfel, CADAC
  GHAME6 decks, from White & Sofge (eds.), Handbook of Intelligent Control, ch. 11, 1992;
  MIT licence) and the constants of shared/vehicle/README.md.

  Loading: FGFDMExec(root_dir=<repo>/aircraft), set_aircraft_path("."), load_model("ghame").

  Conventions
  * Tables are 2-D JSBSim tables, rows alpha (aero/alpha-deg), columns Mach (velocities/mach),
    throttle phi for the specific impulse. JSBSim's 2-D lookup (FGTable) is linear in each
    variable and clamps both interpolation factors to [0, 1]: outside the table range it holds
    the end values (no extrapolation), at both ends of both variables - like CADAC above the
    upper end. Only the table lookups clamp; the build-up terms (cla*alpha, ...) stay linear.
  * Angles in the build-up are in degrees (alpha, beta, surface deflections), body rates in
    rad/s with the damping terms multiplied by b/2V (aero/bi2vel) or cbar/2V (aero/ci2vel).
  * Forces: C_D, C_Y, C_L are stability-axis coefficients (shared/vehicle/README.md), applied in
    JSBSim's stability frame. Moments C_l, C_m, C_n in body axes about the CG (AERORP = CG).
  * Thrust acts along body x through the CG (external force "thrust").

  Property interface (all default 0 unless noted)
    ghame/throttle-cmd          fuel equivalence ratio phi command, clipped to [0, 2]
    ghame/engine-tau-s          engine lag time constant, s (default 0.1; <= 0: no lag)
    ghame/throttle-pos          lagged phi used by the thrust law (output)
    fcs/elevator-cmd-deg        elevator command, deg -> fcs/elevator-pos-deg
    fcs/aileron-cmd-deg         aileron command, deg  -> fcs/left-aileron-pos-deg
    fcs/rudder-cmd-deg          rudder command, deg   -> fcs/rudder-pos-deg
    ghame/deviation/dcl         lift coefficient deviation: C_L * (1 + dcl(t))
    ghame/deviation/dcd         drag coefficient deviation: C_D * (1 + dcd(t))
    ghame/deviation/dct         thrust coefficient deviation: C_T * (1 + dct(t)) (thrust, fuel flow)
    ghame/deviation/drho        density deviation: rho_JSBSim * (1 + drho(h, t)) (see below)
    ghame/deviation/<d>-drift-per-s  drift of each of the four: d(t) = d + drift * sim-time-sec
    ghame/atmosphere/reference-altitude-m, density-gradient-per-km, density-wave-amplitude,
                                density-wavelength-km: drho(h, t) = drho(t) + gradient dh
                                + amplitude sin(2 pi dh / wavelength), dh = (h - reference) in km
    ghame/atmosphere/density-factor   1 + drho(h, t) (output)
    ghame/aero/qbar-psf         the dynamic pressure flown: aero/qbar-psf * density-factor (output)
    ghame/aero/cd, cl, cy, cll, cm, cln   coefficients as applied (deviations included)
    ghame/propulsion/ct, isp-s, thrust-lbf, fuel-flow-pps   thrust law terms (lbf, lbm/s)
    ghame/aero/ghame3-polar     1: lift and drag from the GHAME3 point-mass polar (the guidance
                                model's C_L(alpha, M), C_D(C_L, M); no elevator lift), 0 (default):
                                the GHAME6 6-DoF tables. Moments always come from GHAME6.
    ghame/mismatch/elevator-effectiveness  factor on the cmde and clde terms (default 1)
    ghame/mismatch/isp-scale    factor on Isp (default 1): thrust scales, fuel flow T/Isp does not
    inertia/pointmass-weight-lbs[4..10]  inertia-scale point masses (harness-set, default 0):
                                +w_x at (+-5, 0, 0) m, +w_y at (0, +-a, 0),
                                +w_z at (0, 0, +-a), -2 (w_x + w_y + w_z) at the CG: zero net
                                mass and first moment; adds 2 a^2 (w_y + w_z), 2 a^2 (w_x + w_z),
                                2 a^2 (w_x + w_y) to Ixx, Iyy, Izz.
  Planet: the default is JSBSim's WGS84 rotating Earth (J2 gravity). planets/spherical_fixed.xml
  is the point-mass model's Earth (sphere of radius 6371000 m, no rotation,
  GM = g0 R^2); load it with load_planet() and set simulation/gravity-model = 0 (GM/r^2).
  Density deviation: a factor on the density where the aircraft uses it, not an override. The
  aircraft flies rho = atmosphere/rho-slugs_ft3 * ghame/atmosphere/density-factor: the thrust law
  multiplies by the factor, and the aerodynamic axes use ghame/aero/qbar-psf = aero/qbar-psf *
  factor (JSBSim's own aero/qbar-psf and atmosphere/rho-slugs_ft3 stay those of its atmosphere).
  The factor is a propulsion-section function of the current frame's altitude and time, so the
  deviation has no frame lag; the Mach number does not see it. atmosphere/override/density is
  left alone (JSBSim 1.3 reads it as soon as the property exists, even during run_ic, and its
  atmosphere runs before the systems: a system-computed override would be one frame old and a
  trap at the first run_ic); a user may still set it, the factor then multiplies the override.
  Initialisation: the engine lag and the elevator actuator start at their (limited) commands on
  every frame with simulation/sim-time-sec <= 0 (run_ic, reset), i.e. in steady state.
-->
<fdm_config name="GHAME" version="2.0" release="ALPHA"
    xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
    xsi:noNamespaceSchemaLocation="http://jsbsim.sourceforge.net/JSBSim.xsd">

  <fileheader>
    <author>Generated by aircraft/build_ghame.py</author>
    <description>GHAME (Generic Hypersonic Aerodynamic Model Example), 6-DoF aero and
      air-breathing propulsion from the CADAC GHAME6 decks</description>
    <reference refID="CADAC-GHAME6" author="P. H. Zipfel"
      title="Modeling and Simulation of Aerospace Vehicle Dynamics (CADAC GHAME6 decks)"
      date="2007"/>
    <reference refID="HIC-ch11" author="D. A. White, D. A. Sofge (eds.)"
      title="Handbook of Intelligent Control, ch. 11" date="1992"/>
  </fileheader>

  <metrics>
    <wingarea unit="M2"> 557.42 </wingarea>
    <wingspan unit="M"> 24.38 </wingspan>
    <chord unit="M"> 22.86 </chord>
    <!-- Structural frame: origin at the CG. The deck moments are about the CG. -->
    <location name="AERORP" unit="M"> <x> 0 </x> <y> 0 </y> <z> 0 </z> </location>
    <location name="EYEPOINT" unit="M"> <x> 0 </x> <y> 0 </y> <z> 0 </z> </location>
    <location name="VRP" unit="M"> <x> 0 </x> <y> 0 </y> <z> 0 </z> </location>
  </metrics>

  <!--
    Mass and inertia. Empty (burn-out) vehicle here; the fuel tank (propulsion) adds the fuel
    mass and, through its FUNCTION grain, fill_fraction * (I_full - I_empty) to Ixx, Iyy, Izz.
    The four point masses below form a massless quadrupole at (+-5, 0, +-5) m: weights
    +w, +w (ixz-pp, ixz-mm) and -w, -w (ixz-pm, ixz-mp), set every frame by the flight control
    section to w = -fill_fraction * dJ13 / (4 a^2) (-1400 kg at full
    fuel). They add nothing to the mass, the CG, Ixx, Iyy or Izz and exactly -4 w a^2 to the
    tensor element J13, so the total follows the README's linear law at every fill level (full:
    Ixx, Iyy, Izz, J13 = 1573000, 31600000, 32540000, 380000 kg m2). Match, JSBSim vs README (JSBSim converts KG*M2 with
    1/1.35594 instead of the exact 1/1.3558179): Ixx, Iyy, Izz -9.0e-5 at full, half and empty
    fuel; Ixz -5.7e-5,
    -7.0e-5, -9.0e-5; mass and CG exact.
    Product of inertia: CADAC's GHAME6 puts +380000 kg m2 in its tensor
    element J13 (IBBB0, propulsion.cpp) and uses the tensor as it is in w' = I^-1 (M - w x I w);
    the aircraft matches it. negated_crossproduct_inertia="false": ixz = +integral(x z dm), which
    JSBSim enters as J(1,3) = -ixz (also the property inertia/ixz-slugs_ft2 with the opposite
    sign of ixz); so ixz = -J13 here.
  -->
  <mass_balance negated_crossproduct_inertia="false">
    <ixx unit="KG*M2"> 1180000 </ixx>
    <iyy unit="KG*M2"> 19250000 </iyy>
    <izz unit="KG*M2"> 20200000 </izz>
    <ixy unit="KG*M2"> 0 </ixy>
    <ixz unit="KG*M2"> -240000 </ixz>
    <iyz unit="KG*M2"> 0 </iyz>
    <emptywt unit="KG"> 54431 </emptywt>
    <location name="CG" unit="M"> <x> 0 </x> <y> 0 </y> <z> 0 </z> </location>
    <pointmass name="ixz-pp">
      <weight unit="KG"> 0 </weight>
      <location unit="M"> <x> 5 </x> <y> 0 </y> <z> 5 </z> </location>
    </pointmass>
    <pointmass name="ixz-mm">
      <weight unit="KG"> 0 </weight>
      <location unit="M"> <x> -5 </x> <y> 0 </y> <z> -5 </z> </location>
    </pointmass>
    <pointmass name="ixz-pm">
      <weight unit="KG"> 0 </weight>
      <location unit="M"> <x> 5 </x> <y> 0 </y> <z> -5 </z> </location>
    </pointmass>
    <pointmass name="ixz-mp">
      <weight unit="KG"> 0 </weight>
      <location unit="M"> <x> -5 </x> <y> 0 </y> <z> 5 </z> </location>
    </pointmass>
    <pointmass name="iscale-xp">
      <weight unit="KG"> 0 </weight>
      <location unit="M"> <x> 5 </x> <y> 0 </y> <z> 0 </z> </location>
    </pointmass>
    <pointmass name="iscale-xm">
      <weight unit="KG"> 0 </weight>
      <location unit="M"> <x> -5 </x> <y> 0 </y> <z> 0 </z> </location>
    </pointmass>
    <pointmass name="iscale-yp">
      <weight unit="KG"> 0 </weight>
      <location unit="M"> <x> 0 </x> <y> 5 </y> <z> 0 </z> </location>
    </pointmass>
    <pointmass name="iscale-ym">
      <weight unit="KG"> 0 </weight>
      <location unit="M"> <x> 0 </x> <y> -5 </y> <z> 0 </z> </location>
    </pointmass>
    <pointmass name="iscale-zp">
      <weight unit="KG"> 0 </weight>
      <location unit="M"> <x> 0 </x> <y> 0 </y> <z> 5 </z> </location>
    </pointmass>
    <pointmass name="iscale-zm">
      <weight unit="KG"> 0 </weight>
      <location unit="M"> <x> 0 </x> <y> 0 </y> <z> -5 </z> </location>
    </pointmass>
    <pointmass name="iscale-cg">
      <weight unit="KG"> 0 </weight>
      <location unit="M"> <x> 0 </x> <y> 0 </y> <z> 0 </z> </location>
    </pointmass>
  </mass_balance>

  <!-- JSBSim 1.3 refuses to load an aircraft without ground_reactions. These belly contacts
       are placeholders only; the harness never flies near the ground. -->
  <ground_reactions>
    <contact type="STRUCTURE" name="nose">
      <location unit="M"> <x> -15 </x> <y> 0 </y> <z> -3 </z> </location>
      <static_friction> 0.8 </static_friction>
      <dynamic_friction> 0.5 </dynamic_friction>
      <spring_coeff unit="N/M"> 1.0e7 </spring_coeff>
      <damping_coeff unit="N/M/SEC"> 1.0e6 </damping_coeff>
    </contact>
    <contact type="STRUCTURE" name="left-aft">
      <location unit="M"> <x> 10 </x> <y> -5 </y> <z> -3 </z> </location>
      <static_friction> 0.8 </static_friction>
      <dynamic_friction> 0.5 </dynamic_friction>
      <spring_coeff unit="N/M"> 1.0e7 </spring_coeff>
      <damping_coeff unit="N/M/SEC"> 1.0e6 </damping_coeff>
    </contact>
    <contact type="STRUCTURE" name="right-aft">
      <location unit="M"> <x> 10 </x> <y> 5 </y> <z> -3 </z> </location>
      <static_friction> 0.8 </static_friction>
      <dynamic_friction> 0.5 </dynamic_friction>
      <spring_coeff unit="N/M"> 1.0e7 </spring_coeff>
      <damping_coeff unit="N/M/SEC"> 1.0e6 </damping_coeff>
    </contact>
  </ground_reactions>

  <!-- Scramjet thrust: JSBSim has no scramjet engine, so the thrust law is evaluated in the
       propulsion section (ghame/propulsion/thrust-lbf) and applied here along body x through
       the CG (no moment). -->
  <external_reactions>
    <force name="thrust" frame="BODY">
      <function>
        <property>ghame/propulsion/thrust-lbf</property>
      </function>
      <location unit="M"> <x> 0 </x> <y> 0 </y> <z> 0 </z> </location>
      <direction> <x> 1 </x> <y> 0 </y> <z> 0 </z> </direction>
    </force>
  </external_reactions>

  <!--
    Propulsion: one fuel tank (no engine element). The functions below run at the start of
    JSBSim's propulsion model each frame (after the atmosphere and the alpha/Mach/airspeed
    update, before aerodynamics and external forces), so the thrust applied in a frame uses that
    frame's state:
      T    = Isp(phi, M) * 0.029 * phi * g0 * rho * V * C_T(alpha, M) * A_c    [lbf]
             with C_T = ca(alpha, M) * (1 + dct(t)), g0 = 9.80665 m/s2, A_c = 27.87 m2,
             rho in slug/ft3 (atmosphere/rho-slugs_ft3 * ghame/atmosphere/density-factor), V in ft/s
             (velocities/vt-fps);
             0.029 * g0 * A_c = 279.9050630072361 ft3/s2; T = 0 once the tank is dry.
      mdot = T / (g0 * Isp) [slug/s] = T / Isp [lbm/s], and 0 when Isp = 0 (phi = 0).
    The flight control section feeds -mdot to propulsion/tank[0]/external-flow-rate-pps
    (negative drains) at the next frame, so the tank is integrated by explicit Euler like the
    rest of JSBSim's state.
    The tank properties are declared first (persistent: not reset by reset_to_initial_conditions)
    so that the grain functions can bind to them while the tank is being built.
  -->
  <propulsion>
    <property persistent="true">propulsion/tank[0]/pct-full</property>
    <property persistent="true">ghame/deviation/dct</property>
    <property persistent="true">ghame/deviation/drho</property>
    <property persistent="true">ghame/deviation/drho-drift-per-s</property>
    <property persistent="true">ghame/deviation/dct-drift-per-s</property>
    <property persistent="true">ghame/atmosphere/reference-altitude-m</property>
    <property persistent="true">ghame/atmosphere/density-gradient-per-km</property>
    <property persistent="true">ghame/atmosphere/density-wave-amplitude</property>
    <property persistent="true">ghame/atmosphere/density-wavelength-km</property>
    <property value="1" persistent="true">ghame/mismatch/isp-scale</property>

    <tank type="FUEL" name="fuel">
      <location unit="M"> <x> 0 </x> <y> 0 </y> <z> 0 </z> </location>
      <capacity unit="KG"> 81646 </capacity>
      <contents unit="KG"> 81646 </contents>
      <!-- Fuel inertia increment about the CG: fill_fraction * (I_full - I_empty), kg m2. -->
      <grain_config type="FUNCTION">
        <ixx unit="KG*M2">
          <function> <product> <quotient> <property>propulsion/tank[0]/pct-full</property> <value>100</value> </quotient> <value>393000</value> </product> </function>
        </ixx>
        <iyy unit="KG*M2">
          <function> <product> <quotient> <property>propulsion/tank[0]/pct-full</property> <value>100</value> </quotient> <value>12350000</value> </product> </function>
        </iyy>
        <izz unit="KG*M2">
          <function> <product> <quotient> <property>propulsion/tank[0]/pct-full</property> <value>100</value> </quotient> <value>12340000</value> </product> </function>
        </izz>
      </grain_config>
    </tank>

    <function name="ghame/atmosphere/density-factor">
      <description>1 + drho(h, t): drho + drift t + gradient dh + amplitude sin(2 pi dh /
        wavelength), dh = h - reference altitude in km (no wave when the amplitude is 0 or the
        wavelength is not positive)</description>
      <sum>
        <sum> <value>1</value> <property>ghame/deviation/drho</property> <product> <property>ghame/deviation/drho-drift-per-s</property> <property>simulation/sim-time-sec</property> </product> </sum>
        <product> <property>ghame/atmosphere/density-gradient-per-km</property> <quotient> <difference> <property>position/h-sl-meters</property> <property>ghame/atmosphere/reference-altitude-m</property> </difference> <value>1000</value> </quotient> </product>
        <ifthen>
          <and> <nq> <property>ghame/atmosphere/density-wave-amplitude</property> <value>0</value> </nq> <gt> <property>ghame/atmosphere/density-wavelength-km</property> <value>0</value> </gt> </and>
          <product> <property>ghame/atmosphere/density-wave-amplitude</property> <sin> <quotient> <product> <value>6.283185307179586</value>
            <quotient> <difference> <property>position/h-sl-meters</property> <property>ghame/atmosphere/reference-altitude-m</property> </difference> <value>1000</value> </quotient> </product> <property>ghame/atmosphere/density-wavelength-km</property> </quotient> </sin> </product>
          <value>0</value>
        </ifthen>
      </sum>
    </function>

    <function name="ghame/propulsion/ct">
      <description>Thrust coefficient C_T = capture area ratio ca(alpha, M) (1 + dct(t))
      </description>
      <product>
        <table> <!-- ca_vs_alpha_mach: capture area ratio;  9 alpha(deg)-row, 13 Mach-col -->
          <independentVar lookup="row">aero/alpha-deg</independentVar>
          <independentVar lookup="column">velocities/mach</independentVar>
          <tableData>
                    0.4      0.6      0.8      0.9     0.95     1.05      1.2      1.5        2        3        6       12       24
            -3  1.09449  0.53018  0.31459  0.26226  0.24452  0.22157  0.20981  0.23464  0.34159  0.62377  1.45141  2.76052  4.68122
             0  1.18766  0.58304  0.35204  0.29597  0.27698  0.25238  0.23978  0.26638  0.38098  0.68332  1.57007  2.97269  5.03057
             3  1.28082   0.6359   0.3895  0.32969  0.30943  0.28319  0.26975  0.29813  0.42037  0.74286  1.68873  3.18486  5.37993
             6  1.37399  0.68875  0.42696  0.36341  0.34188  0.31401  0.29973  0.32987  0.45975   0.8024  1.80739  3.39702  5.72929
             9  1.46715  0.74161  0.46441  0.39713  0.37433  0.34482   0.3297  0.36162  0.49914  0.86194  1.92605  3.60919  6.07865
            12  1.56032  0.79447  0.50187  0.43085  0.40679  0.37563  0.35967  0.39337  0.53852  0.92148  2.04471  3.82136  6.42801
            15  1.65348  0.84732  0.53933  0.46457  0.43924  0.40644  0.38964  0.42511  0.57791  0.98102  2.16336  4.03352  6.77737
            18  1.74664  0.90018  0.57678  0.49829  0.47169  0.43726  0.41962  0.45686  0.61729  1.04057  2.28202  4.24569  7.12673
            21  1.83981  0.95304  0.61424  0.53201  0.50414  0.46807  0.44959   0.4886  0.65668  1.10011  2.40068  4.45786  7.47609
          </tableData>
        </table>
        <sum> <value>1</value> <property>ghame/deviation/dct</property> <product> <property>ghame/deviation/dct-drift-per-s</property> <property>simulation/sim-time-sec</property> </product> </sum>
      </product>
    </function>

    <function name="ghame/propulsion/isp-s">
      <description>Specific impulse spi(phi, M) * isp-scale, s</description>
      <product>
        <table> <!-- spi_vs_throttle_mach: specific impulse;  9 throttle-row, 13 Mach-col -->
          <independentVar lookup="row">ghame/throttle-pos</independentVar>
          <independentVar lookup="column">velocities/mach</independentVar>
          <tableData>
                        0.4        0.6        0.8        0.9       0.95       1.05        1.2        1.5          2          3          6        12       24
               0          0          0          0          0          0          0          0          0          0          0          0         0        0
            0.25    1693.15    1693.15     1686.9  1682.2125  1679.0875     1661.9     1636.9    1568.15    1443.15    1568.15    1318.15    755.65   505.65
             0.5  2262.3999  2262.3999  2253.5625  2246.9343  2242.5156  2218.2126  2182.8625  2085.6499     1908.9  2085.6499  1732.1499   936.775  583.275
            0.75  2699.6499  2699.6499   2688.825  2680.7063  2675.2937  2645.5249  2602.2251  2483.1499  2266.6501  2483.1499  2050.1499    1075.9    642.9
               1  3068.1499  3068.1499  3055.6499  3046.2749  3040.0249  3005.6499  2955.6499  2818.1499  2568.1499  2818.1499  2318.1499   1193.15   693.15
            1.25  3392.6501  3392.6501  3378.6748  3368.1936  3361.2063  3322.7749   3266.875  3113.1499  2833.6499  3113.1499  2554.1501    1296.4    737.4
             1.5  3686.8999  3686.8999  3671.5874   3660.103  3652.4468  3610.3374  3549.0874  3380.6499  3074.3999  3380.6499  2768.1499  1390.025  777.525
            1.75  3956.4001  3956.4001  3939.8625  3927.4595  3919.1907  3873.7124  3807.5625  3625.6499  3294.8999  3625.6499  2964.1501  1475.775  814.275
               2  4206.6499  4206.6499  4188.9751  4175.7188  4166.8813  4118.2749   4047.575  3853.1499  3499.6499  3853.1499  3146.1499    1555.4    848.4
          </tableData>
        </table>
        <property>ghame/mismatch/isp-scale</property>
      </product>
    </function>

    <function name="ghame/propulsion/thrust-lbf">
      <description>Thrust T = Isp 0.029 phi g0 rho V C_T A_c, lbf</description>
      <product>
        <value>279.9050630072361</value>
        <property>ghame/propulsion/isp-s</property>
        <property>ghame/throttle-pos</property>
        <property>atmosphere/rho-slugs_ft3</property>
        <property>ghame/atmosphere/density-factor</property>
        <property>velocities/vt-fps</property>
        <property>ghame/propulsion/ct</property>
        <ifthen>
          <gt> <property>propulsion/tank[0]/contents-lbs</property> <value>0</value> </gt>
          <value>1</value>
          <value>0</value>
        </ifthen>
      </product>
    </function>

    <function name="ghame/propulsion/fuel-flow-pps">
      <description>Fuel flow T / (g0 Isp) in lbm/s; 0 when Isp = 0 (phi = 0)</description>
      <ifthen>
        <gt> <property>ghame/propulsion/isp-s</property> <value>0</value> </gt>
        <quotient>
          <property>ghame/propulsion/thrust-lbf</property>
          <property>ghame/propulsion/isp-s</property>
        </quotient>
        <value>0</value>
      </ifthen>
    </function>
  </propulsion>

  <!-- The attitude autopilot (systems/autopilot.xml): its channels run before the flight
       control's in every frame and write fcs/*-cmd-deg while ghame/ap/engage = 1. -->
  <system file="systems/autopilot"/>
  <!-- The measurement channels and their lag (systems/sensors.xml; off by default). -->
  <system file="systems/sensors"/>

  <flight_control name="GHAME FCS">
    <property>ghame/throttle-cmd</property>
    <property value="0.1" persistent="true">ghame/engine-tau-s</property>
    <property>fcs/elevator-cmd-deg</property>
    <property>fcs/aileron-cmd-deg</property>
    <property>fcs/rudder-cmd-deg</property>

    <!-- Engine: phi = first-order lag of the command clipped to [0, 2], exact for a
         command held over the frame: phi <- u + (phi - u) exp(-dt / tau). tau <= 0: no lag. -->
    <channel name="Engine">
      <pure_gain name="ghame/throttle-cmd-limited">
        <input>ghame/throttle-cmd</input>
        <gain>1</gain>
        <clipto> <min>0</min> <max>2</max> </clipto>
      </pure_gain>
      <fcs_function name="ghame/throttle-pos">
        <function>
          <ifthen>
            <or> <le> <property>simulation/sim-time-sec</property> <value>0</value> </le>
                 <le> <property>ghame/engine-tau-s</property> <value>0</value> </le> </or>
            <property>ghame/throttle-cmd-limited</property>
            <sum>
              <property>ghame/throttle-cmd-limited</property>
              <product>
                <difference> <property>ghame/throttle-pos</property>
                             <property>ghame/throttle-cmd-limited</property> </difference>
                <exp> <quotient> <product> <value>-1</value> <property>simulation/dt</property>
                      </product> <property>ghame/engine-tau-s</property> </quotient> </exp>
              </product>
            </sum>
          </ifthen>
        </function>
      </fcs_function>
    </channel>

    <!-- Fuel: drain the tank by the fuel flow of the previous frame (explicit Euler), and keep
         the Ixz point-mass quadrupole (mass_balance) at fill_fraction * dIxz. -->
    <channel name="Fuel and inertia">
      <pure_gain name="ghame/propulsion/tank-flow-pps">
        <input>ghame/propulsion/fuel-flow-pps</input>
        <gain>-1</gain>
        <output>propulsion/tank[0]/external-flow-rate-pps</output>
      </pure_gain>
      <fcs_function name="ghame/inertia/ixz-pointmass-lbs">
        <function>
          <product>
            <quotient> <property>propulsion/tank[0]/pct-full</property> <value>100</value> </quotient>
            <value>-3086.471670588286</value>
          </product>
        </function>
        <output>inertia/pointmass-weight-lbs[0]</output>
        <output>inertia/pointmass-weight-lbs[1]</output>
      </fcs_function>
      <pure_gain name="ghame/inertia/ixz-pointmass-negative-lbs">
        <input>ghame/inertia/ixz-pointmass-lbs</input>
        <gain>-1</gain>
        <output>inertia/pointmass-weight-lbs[2]</output>
        <output>inertia/pointmass-weight-lbs[3]</output>
      </pure_gain>
    </channel>

    <!-- Surface actuators (CADAC GHAME6 mact 2, the same on all three surfaces): second order,
         wn 50 rad/s, zeta 0.7, +-20 deg, 400 deg/s.
         States delta (fcs/*-pos-deg) and delta_dot (ghame/<surface>/rate-dps) advance by the
         exact zero-order-hold solution of the linear actuator over the frame (any dt), then
         the limits act inside the loop: the position step is limited to 400 deg/s * dt and
         to +-20 deg, the rate to +-400 deg/s and to 0 when pushing against a position
         stop. Every frame with simulation/sim-time-sec <= 0 starts them at the command. -->
    <channel name="Elevator actuator">
      <pure_gain name="ghame/elevator/cmd-limited-deg">
        <input>fcs/elevator-cmd-deg</input>
        <gain>1</gain>
        <clipto> <min>-20</min> <max>20</max> </clipto>
      </pure_gain>
      <fcs_function name="ghame/actuator/phi11">
        <function> <product> <exp> <product> <value>-35</value> <property>simulation/dt</property> </product> </exp> <sum> <cos> <product> <value>35.70714214271425</value> <property>simulation/dt</property> </product> </cos> <product> <value>0.9801960588196069</value> <sin> <product> <value>35.70714214271425</value> <property>simulation/dt</property> </product> </sin> </product> </sum> </product> </function>
      </fcs_function>
      <fcs_function name="ghame/actuator/phi12">
        <function> <product> <exp> <product> <value>-35</value> <property>simulation/dt</property> </product> </exp> <product> <value>0.0280056016805602</value> <sin> <product> <value>35.70714214271425</value> <property>simulation/dt</property> </product> </sin> </product> </product> </function>
      </fcs_function>
      <fcs_function name="ghame/actuator/phi21">
        <function> <product> <exp> <product> <value>-35</value> <property>simulation/dt</property> </product> </exp> <product> <value>-70.0140042014005</value> <sin> <product> <value>35.70714214271425</value> <property>simulation/dt</property> </product> </sin> </product> </product> </function>
      </fcs_function>
      <fcs_function name="ghame/actuator/phi22">
        <function> <product> <exp> <product> <value>-35</value> <property>simulation/dt</property> </product> </exp> <difference> <cos> <product> <value>35.70714214271425</value> <property>simulation/dt</property> </product> </cos> <product> <value>0.9801960588196069</value> <sin> <product> <value>35.70714214271425</value> <property>simulation/dt</property> </product> </sin> </product> </difference> </product> </function>
      </fcs_function>
      <fcs_function name="ghame/elevator/pos-next-deg">
        <function>
          <ifthen>
            <le> <property>simulation/sim-time-sec</property> <value>0</value> </le>
            <property>ghame/elevator/cmd-limited-deg</property>
            <max>
              <difference> <property>fcs/elevator-pos-deg</property> <product> <value>400</value> <property>simulation/dt</property> </product> </difference>
              <min>
                <sum> <property>fcs/elevator-pos-deg</property> <product> <value>400</value> <property>simulation/dt</property> </product> </sum>
                <sum>
                  <property>ghame/elevator/cmd-limited-deg</property>
                  <product> <property>ghame/actuator/phi11</property> <difference> <property>fcs/elevator-pos-deg</property> <property>ghame/elevator/cmd-limited-deg</property> </difference> </product>
                  <product> <property>ghame/actuator/phi12</property> <property>ghame/elevator/rate-dps</property> </product>
                </sum>
              </min>
            </max>
          </ifthen>
        </function>
        <clipto> <min>-20</min> <max>20</max> </clipto>
      </fcs_function>
      <fcs_function name="ghame/elevator/rate-next-dps">
        <function>
          <ifthen>
            <le> <property>simulation/sim-time-sec</property> <value>0</value> </le>
            <value>0</value>
            <sum>
              <product> <property>ghame/actuator/phi21</property> <difference> <property>fcs/elevator-pos-deg</property> <property>ghame/elevator/cmd-limited-deg</property> </difference> </product>
              <product> <property>ghame/actuator/phi22</property> <property>ghame/elevator/rate-dps</property> </product>
            </sum>
          </ifthen>
        </function>
        <clipto> <min>-400</min> <max>400</max> </clipto>
      </fcs_function>
      <fcs_function name="ghame/elevator/rate-dps">
        <function>
          <ifthen>
            <or>
              <and> <ge> <property>ghame/elevator/pos-next-deg</property> <value>20</value> </ge>
                    <gt> <property>ghame/elevator/rate-next-dps</property> <value>0</value> </gt> </and>
              <and> <le> <property>ghame/elevator/pos-next-deg</property> <value>-20</value> </le>
                    <lt> <property>ghame/elevator/rate-next-dps</property> <value>0</value> </lt> </and>
            </or>
            <value>0</value>
            <property>ghame/elevator/rate-next-dps</property>
          </ifthen>
        </function>
      </fcs_function>
      <pure_gain name="ghame/elevator/pos-deg">
        <input>ghame/elevator/pos-next-deg</input>
        <gain>1</gain>
        <output>fcs/elevator-pos-deg</output>
      </pure_gain>
    </channel>
    <channel name="Aileron actuator">
      <pure_gain name="ghame/aileron/cmd-limited-deg">
        <input>fcs/aileron-cmd-deg</input>
        <gain>1</gain>
        <clipto> <min>-20</min> <max>20</max> </clipto>
      </pure_gain>

      <fcs_function name="ghame/aileron/pos-next-deg">
        <function>
          <ifthen>
            <le> <property>simulation/sim-time-sec</property> <value>0</value> </le>
            <property>ghame/aileron/cmd-limited-deg</property>
            <max>
              <difference> <property>fcs/left-aileron-pos-deg</property> <product> <value>400</value> <property>simulation/dt</property> </product> </difference>
              <min>
                <sum> <property>fcs/left-aileron-pos-deg</property> <product> <value>400</value> <property>simulation/dt</property> </product> </sum>
                <sum>
                  <property>ghame/aileron/cmd-limited-deg</property>
                  <product> <property>ghame/actuator/phi11</property> <difference> <property>fcs/left-aileron-pos-deg</property> <property>ghame/aileron/cmd-limited-deg</property> </difference> </product>
                  <product> <property>ghame/actuator/phi12</property> <property>ghame/aileron/rate-dps</property> </product>
                </sum>
              </min>
            </max>
          </ifthen>
        </function>
        <clipto> <min>-20</min> <max>20</max> </clipto>
      </fcs_function>
      <fcs_function name="ghame/aileron/rate-next-dps">
        <function>
          <ifthen>
            <le> <property>simulation/sim-time-sec</property> <value>0</value> </le>
            <value>0</value>
            <sum>
              <product> <property>ghame/actuator/phi21</property> <difference> <property>fcs/left-aileron-pos-deg</property> <property>ghame/aileron/cmd-limited-deg</property> </difference> </product>
              <product> <property>ghame/actuator/phi22</property> <property>ghame/aileron/rate-dps</property> </product>
            </sum>
          </ifthen>
        </function>
        <clipto> <min>-400</min> <max>400</max> </clipto>
      </fcs_function>
      <fcs_function name="ghame/aileron/rate-dps">
        <function>
          <ifthen>
            <or>
              <and> <ge> <property>ghame/aileron/pos-next-deg</property> <value>20</value> </ge>
                    <gt> <property>ghame/aileron/rate-next-dps</property> <value>0</value> </gt> </and>
              <and> <le> <property>ghame/aileron/pos-next-deg</property> <value>-20</value> </le>
                    <lt> <property>ghame/aileron/rate-next-dps</property> <value>0</value> </lt> </and>
            </or>
            <value>0</value>
            <property>ghame/aileron/rate-next-dps</property>
          </ifthen>
        </function>
      </fcs_function>
      <pure_gain name="ghame/aileron/pos-deg">
        <input>ghame/aileron/pos-next-deg</input>
        <gain>1</gain>
        <output>fcs/left-aileron-pos-deg</output>
      </pure_gain>
    </channel>
    <channel name="Rudder actuator">
      <pure_gain name="ghame/rudder/cmd-limited-deg">
        <input>fcs/rudder-cmd-deg</input>
        <gain>1</gain>
        <clipto> <min>-20</min> <max>20</max> </clipto>
      </pure_gain>

      <fcs_function name="ghame/rudder/pos-next-deg">
        <function>
          <ifthen>
            <le> <property>simulation/sim-time-sec</property> <value>0</value> </le>
            <property>ghame/rudder/cmd-limited-deg</property>
            <max>
              <difference> <property>fcs/rudder-pos-deg</property> <product> <value>400</value> <property>simulation/dt</property> </product> </difference>
              <min>
                <sum> <property>fcs/rudder-pos-deg</property> <product> <value>400</value> <property>simulation/dt</property> </product> </sum>
                <sum>
                  <property>ghame/rudder/cmd-limited-deg</property>
                  <product> <property>ghame/actuator/phi11</property> <difference> <property>fcs/rudder-pos-deg</property> <property>ghame/rudder/cmd-limited-deg</property> </difference> </product>
                  <product> <property>ghame/actuator/phi12</property> <property>ghame/rudder/rate-dps</property> </product>
                </sum>
              </min>
            </max>
          </ifthen>
        </function>
        <clipto> <min>-20</min> <max>20</max> </clipto>
      </fcs_function>
      <fcs_function name="ghame/rudder/rate-next-dps">
        <function>
          <ifthen>
            <le> <property>simulation/sim-time-sec</property> <value>0</value> </le>
            <value>0</value>
            <sum>
              <product> <property>ghame/actuator/phi21</property> <difference> <property>fcs/rudder-pos-deg</property> <property>ghame/rudder/cmd-limited-deg</property> </difference> </product>
              <product> <property>ghame/actuator/phi22</property> <property>ghame/rudder/rate-dps</property> </product>
            </sum>
          </ifthen>
        </function>
        <clipto> <min>-400</min> <max>400</max> </clipto>
      </fcs_function>
      <fcs_function name="ghame/rudder/rate-dps">
        <function>
          <ifthen>
            <or>
              <and> <ge> <property>ghame/rudder/pos-next-deg</property> <value>20</value> </ge>
                    <gt> <property>ghame/rudder/rate-next-dps</property> <value>0</value> </gt> </and>
              <and> <le> <property>ghame/rudder/pos-next-deg</property> <value>-20</value> </le>
                    <lt> <property>ghame/rudder/rate-next-dps</property> <value>0</value> </lt> </and>
            </or>
            <value>0</value>
            <property>ghame/rudder/rate-next-dps</property>
          </ifthen>
        </function>
      </fcs_function>
      <pure_gain name="ghame/rudder/pos-deg">
        <input>ghame/rudder/pos-next-deg</input>
        <gain>1</gain>
        <output>fcs/rudder-pos-deg</output>
      </pure_gain>
    </channel>
  </flight_control>

  <!--
    Aerodynamics (shared/vehicle/README.md, 6-DoF model; alpha, beta, deflections in deg,
    p, q, r in rad/s). The coefficient functions run first in each frame (JSBSim evaluates an
    aerodynamics section's own functions before its axes) and include the deviations; the axes
    only multiply by qbar S (and b or cbar), with the qbar flown (ghame/aero/qbar-psf: JSBSim's qbar times the
    density factor of the propulsion section).
  -->
  <aerodynamics>
    <property persistent="true">ghame/deviation/dcl</property>
    <property persistent="true">ghame/deviation/dcd</property>
    <property persistent="true">ghame/aero/ghame3-polar</property>
    <property value="1" persistent="true">ghame/mismatch/elevator-effectiveness</property>
    <property persistent="true">ghame/deviation/dcl-drift-per-s</property>
    <property persistent="true">ghame/deviation/dcd-drift-per-s</property>

    <function name="ghame/aero/qbar-psf">
      <description>Dynamic pressure flown: qbar * (1 + drho(h, t)), psf</description>
      <product> <property>aero/qbar-psf</property> <property>ghame/atmosphere/density-factor</property> </product>
    </function>

    <function name="ghame/aero/cd-ghame6">
      <description>GHAME6 C_D = cd0 + cda alpha (no deviation), stability axes</description>
      <sum>
        <table> <!-- cd0_vs_alpha_mach: reference drag coefficient;  9 alpha(deg)-row, 13 Mach-col -->
          <independentVar lookup="row">aero/alpha-deg</independentVar>
          <independentVar lookup="column">velocities/mach</independentVar>
          <tableData>
                     0.4       0.6       0.8       0.9      0.95      1.05       1.2       1.5         2         3         6        12        24
            -3   0.02941   0.03035   0.03127   0.03633   0.04871   0.06964   0.07106   0.07076   0.06228   0.04472   0.02961   0.02122   0.01766
             0   0.03594   0.03714   0.04141   0.04936   0.06265   0.08447   0.08354   0.08047   0.07067   0.05161   0.03553   0.02584    0.0215
             3   0.03261   0.03394   0.03647   0.04104   0.05359   0.07359   0.07468   0.07486   0.06681   0.04947   0.03502   0.02583    0.0215
             6   0.01436   0.01489   0.01049   0.01345   0.02174   0.04174   0.04369   0.05006   0.04731   0.03597   0.02594   0.02021   0.01685
             9  -0.02306  -0.02386  -0.04433  -0.03845  -0.04007   -0.0209  -0.01598    0.0001   0.00808   0.00925   0.00672   0.00797   0.00672
            12  -0.08415  -0.09375  -0.13162  -0.13204  -0.14179  -0.12953  -0.09461  -0.07789  -0.05773  -0.03957  -0.02957  -0.01836  -0.01507
            15  -0.18718  -0.23091  -0.25573  -0.25708  -0.26424  -0.25284  -0.23458  -0.17409   -0.1419  -0.10402  -0.07789  -0.05742  -0.04744
            18  -0.31882  -0.40962  -0.38482  -0.39617   -0.4082   -0.4232  -0.38219  -0.31589  -0.26256  -0.19187  -0.14391  -0.11319  -0.09366
            21  -0.47897  -0.62884  -0.54072  -0.56164   -0.5777  -0.62233  -0.56587  -0.48309  -0.40512  -0.29579  -0.22221  -0.17988  -0.14894
          </tableData>
        </table>
        <product>
          <table> <!-- cda_vs_alpha_mach: alpha drag derivative (per deg);  9 alpha(deg)-row, 13 Mach-col -->
            <independentVar lookup="row">aero/alpha-deg</independentVar>
            <independentVar lookup="column">velocities/mach</independentVar>
            <tableData>
                       0.4       0.6       0.8       0.9      0.95      1.05       1.2       1.5         2         3         6        12        24
              -3  -0.00323  -0.00348  -0.00507  -0.00646  -0.00677  -0.00716  -0.00588  -0.00475  -0.00419  -0.00356  -0.00319  -0.00256  -0.00213
               0  -0.00107   -0.0012  -0.00173  -0.00157  -0.00163  -0.00132  -0.00121  -0.00137  -0.00151  -0.00158   -0.0018  -0.00153  -0.00128
               3    0.0011   0.00109    0.0016   0.00331   0.00352   0.00453   0.00347   0.00201   0.00117    0.0004  -0.00041  -0.00051  -0.00043
               6   0.00415   0.00425   0.00595   0.00764   0.00858   0.00939   0.00838   0.00607   0.00448   0.00281   0.00139   0.00068   0.00056
               9   0.00794    0.0082    0.0115   0.01248   0.01444   0.01514   0.01402     0.011   0.00841   0.00554   0.00347   0.00204   0.00169
              12   0.01227   0.01323   0.01769   0.01907   0.02153   0.02275   0.01922   0.01645   0.01309   0.00908   0.00619   0.00407   0.00336
              15   0.01816   0.02137   0.02453   0.02588   0.02791    0.0291   0.02683    0.0215   0.01766   0.01269   0.00896    0.0064   0.00529
              18   0.02424   0.02993   0.02995    0.0317    0.0338   0.03633   0.03326   0.02777   0.02305   0.01663   0.01197   0.00904   0.00749
              21   0.03033   0.03849   0.03537   0.03752   0.03969   0.04357   0.03969   0.03404   0.02844   0.02057   0.01498   0.01169   0.00968
            </tableData>
          </table>
          <property>aero/alpha-deg</property>
        </product>
      </sum>
    </function>
    <function name="ghame/aero/cl-ghame6">
      <description>GHAME6 C_L = cl0 + cla alpha + clde de eff (no deviation), stability axes</description>
      <sum>
        <table> <!-- cl0_vs_alpha_mach: reference lift coeff;  9 alpha(deg)-row, 13 Mach-col -->
          <independentVar lookup="row">aero/alpha-deg</independentVar>
          <independentVar lookup="column">velocities/mach</independentVar>
          <tableData>
                     0.4       0.6       0.8       0.9      0.95      1.05       1.2       1.5         2         3         6        12        24
            -3   0.04508   0.05491   0.04723   0.06222   0.06411   0.07569   0.06492   0.04782    0.0348   0.01583  -0.00175  -0.00547  -0.00468
             0  -0.03575   -0.0381  -0.04375    -0.038    -0.038   -0.0315  -0.03675  -0.03905  -0.02965  -0.02475  -0.02075  -0.01871  -0.01562
             3  -0.11693   -0.1169  -0.13532  -0.13317  -0.14505  -0.13861  -0.14068  -0.12433  -0.09539  -0.06776  -0.04593  -0.03483  -0.02893
             6  -0.22054  -0.21782  -0.23228  -0.22108  -0.25401  -0.23254  -0.25132  -0.21391  -0.16617  -0.11392   -0.0791  -0.05409  -0.04481
             9  -0.32599  -0.32773  -0.33138  -0.30955  -0.34726  -0.35937   -0.3657  -0.31249  -0.24995  -0.17259  -0.12465  -0.08445  -0.06985
            12   -0.4196  -0.43704  -0.43095  -0.43224  -0.44946  -0.49158  -0.42414  -0.41519  -0.34693  -0.24957  -0.18941  -0.14139  -0.11688
            15  -0.56105  -0.58493  -0.53773  -0.53748  -0.52428  -0.52394  -0.53246  -0.48735  -0.42815  -0.32392  -0.26223  -0.21567  -0.17836
            18  -0.72859  -0.68972  -0.61593  -0.60137  -0.52399  -0.54559   -0.6464  -0.53332  -0.49102  -0.38885  -0.34431  -0.30273  -0.25036
            21   -0.9232  -0.80347  -0.69635  -0.65836   -0.5002  -0.54335  -0.77975  -0.56663  -0.54949  -0.45683   -0.4364  -0.40437  -0.33438
          </tableData>
        </table>
        <product>
          <table> <!-- cla_vs_alpha_mach: lift slope derivative (per deg);  9 alpha(deg)-row, 13 Mach-col -->
            <independentVar lookup="row">aero/alpha-deg</independentVar>
            <independentVar lookup="column">velocities/mach</independentVar>
            <tableData>
                      0.4      0.6      0.8      0.9     0.95     1.05      1.2      1.5        2        3        6       12       24
              -3  0.05483  0.05972   0.0617  0.06832  0.07085  0.07335  0.07145  0.05858  0.04392  0.02805  0.01379  0.00956  0.00794
               0  0.05472  0.05805  0.06173  0.06613  0.07078  0.07272  0.06948  0.05817  0.04417  0.02854  0.01513  0.01012   0.0084
               3   0.0546  0.05638  0.06177  0.06395  0.07072  0.07208  0.06752  0.05775  0.04442  0.02904  0.01647  0.01068  0.00886
               6  0.05827  0.05833  0.06255  0.06275   0.0717  0.06993  0.06987   0.0583  0.04527  0.02967  0.01815  0.01139  0.00946
               9  0.06087   0.0617  0.06328  0.06192  0.07006  0.07203  0.07093  0.05973   0.0472  0.03138  0.02038  0.01297  0.01076
              12  0.06092  0.06287   0.0637  0.06452  0.06976   0.0747  0.06717  0.06097  0.04957  0.03409  0.02342   0.0163   0.0135
              15   0.0644  0.06678  0.06455  0.06533  0.06792  0.06927  0.06722  0.05978  0.05017  0.03582  0.02613  0.01986  0.01645
              18  0.06872  0.06725  0.06368  0.06343  0.06215  0.06448  0.06847  0.05725   0.0495  0.03651  0.02863  0.02319  0.01921
              21  0.07303  0.06772  0.06282  0.06153  0.05638   0.0597  0.06972  0.05472  0.04882   0.0372  0.03112  0.02652  0.02197
            </tableData>
          </table>
          <property>aero/alpha-deg</property>
        </product>
        <product>
          <table> <!-- clde_vs_alpha_mach: elevator control derivative (per deg);  9 alpha(deg)-row, 13 Mach-col -->
            <independentVar lookup="row">aero/alpha-deg</independentVar>
            <independentVar lookup="column">velocities/mach</independentVar>
            <tableData>
                      0.4      0.6      0.8      0.9     0.95    1.05      1.2      1.5        2        3        6       12       24
              -3  0.00055  0.00055  0.00061  0.00069  0.00053  0.0005  0.00036  0.00037  0.00031  0.00021  0.00021  0.00019  0.00019
               0  0.00055  0.00055  0.00061  0.00069  0.00053  0.0005  0.00036  0.00037  0.00031  0.00021  0.00021  0.00019  0.00019
               3  0.00055  0.00055  0.00061  0.00069  0.00053  0.0005  0.00036  0.00037  0.00031  0.00021  0.00021  0.00019  0.00019
               6  0.00055  0.00055  0.00061  0.00069  0.00053  0.0005  0.00036  0.00037  0.00031  0.00021  0.00021  0.00019  0.00019
               9  0.00055  0.00055  0.00061  0.00069  0.00053  0.0005  0.00036  0.00037  0.00031  0.00021  0.00021  0.00019  0.00019
              12  0.00055  0.00055  0.00061  0.00069  0.00053  0.0005  0.00036  0.00037  0.00031  0.00021  0.00021  0.00019  0.00019
              15  0.00055  0.00055  0.00061  0.00069  0.00053  0.0005  0.00036  0.00037  0.00031  0.00021  0.00021  0.00019  0.00019
              18  0.00055  0.00055  0.00061  0.00069  0.00053  0.0005  0.00036  0.00037  0.00031  0.00021  0.00021  0.00019  0.00019
              21  0.00055  0.00055  0.00061  0.00069  0.00053  0.0005  0.00036  0.00037  0.00031  0.00021  0.00021  0.00019  0.00019
            </tableData>
          </table>
          <property>fcs/elevator-pos-deg</property>
          <property>ghame/mismatch/elevator-effectiveness</property>
        </product>
      </sum>
    </function>
    <function name="ghame/aero/cl-ghame3">
      <description>GHAME3 polar C_L* = cla0 + cla alpha (no deviation)</description>
      <sum>
        <table> <!-- cla0_vs_mach -->
          <independentVar>velocities/mach</independentVar>
          <tableData>
             0.4  -0.0418
             0.6  -0.0424
             0.8  -0.0454
             0.9  -0.0412
            0.95  -0.0371
            1.05  -0.0313
             1.2  -0.0409
             1.5  -0.0401
               2  -0.0327
               3  -0.0283
               6  -0.0257
              12  -0.024
              24  -0.02
          </tableData>
        </table>
        <product>
          <table> <!-- cla_vs_mach -->
            <independentVar>velocities/mach</independentVar>
            <tableData>
               0.4  0.0304
               0.6  0.0311
               0.8  0.032
               0.9  0.0324
              0.95  0.0353
              1.05  0.0362
               1.2  0.035
               1.5  0.03
                 2  0.0241
                 3  0.0166
                 6  0.0109
                12  0.0077
                24  0.0064
            </tableData>
          </table>
          <property>aero/alpha-deg</property>
        </product>
      </sum>
    </function>
    <function name="ghame/aero/cd-ghame3">
      <description>GHAME3 polar C_D* = cd0 + ckk (C_L* - cl0)^2 (no deviation)</description>
      <sum>
        <table> <!-- cd0_vs_mach -->
          <independentVar>velocities/mach</independentVar>
          <tableData>
             0.4  0.034
             0.6  0.0337
             0.8  0.0382
             0.9  0.0477
            0.95  0.06
            1.05  0.0827
             1.2  0.0816
             1.5  0.078
               2  0.0689
               3  0.0503
               6  0.0347
              12  0.0252
              24  0.0209
          </tableData>
        </table>
        <product>
          <table> <!-- ckk_vs_mach -->
            <independentVar>velocities/mach</independentVar>
            <tableData>
               0.4  0.3492
               0.6  0.4136
               0.8  0.4356
               0.9  0.441
              0.95  0.4229
              1.05  0.419
               1.2  0.3894
               1.5  0.4574
                 2  0.5586
                 3  0.8381
                 6  1.2739
                12  1.7523
                24  2.0709
            </tableData>
          </table>
          <pow>
            <difference>
              <property>ghame/aero/cl-ghame3</property>
              <table> <!-- cl0_vs_mach -->
                <independentVar>velocities/mach</independentVar>
                <tableData>
                   0.4  0.0195
                   0.6  0.0363
                   0.8  0.0177
                   0.9  0.006
                  0.95  0.019
                  1.05  0.0191
                   1.2  0.0038
                   1.5  0.0143
                     2  0.0149
                     3  0.0106
                     6  0.0059
                    12  0.002
                    24  0.0018
                </tableData>
              </table>
            </difference>
            <value>2</value>
          </pow>
        </product>
      </sum>
    </function>
    <function name="ghame/aero/cd">
      <description>C_D = (GHAME3 polar or GHAME6) (1 + dcd), stability axes</description>
      <product>
        <ifthen>
          <eq> <property>ghame/aero/ghame3-polar</property> <value>1</value> </eq>
          <property>ghame/aero/cd-ghame3</property>
          <property>ghame/aero/cd-ghame6</property>
        </ifthen>
        <sum> <value>1</value> <property>ghame/deviation/dcd</property> <product> <property>ghame/deviation/dcd-drift-per-s</property> <property>simulation/sim-time-sec</property> </product> </sum>
      </product>
    </function>
    <function name="ghame/aero/cl">
      <description>C_L = (GHAME3 polar or GHAME6) (1 + dcl), stability axes</description>
      <product>
        <ifthen>
          <eq> <property>ghame/aero/ghame3-polar</property> <value>1</value> </eq>
          <property>ghame/aero/cl-ghame3</property>
          <property>ghame/aero/cl-ghame6</property>
        </ifthen>
        <sum> <value>1</value> <property>ghame/deviation/dcl</property> <product> <property>ghame/deviation/dcl-drift-per-s</property> <property>simulation/sim-time-sec</property> </product> </sum>
      </product>
    </function>
    <function name="ghame/aero/cy">
      <description>C_Y = cyb beta + cyda da + cydr dr, stability axes</description>
      <sum>
        <product>
          <table> <!-- cyb_vs_alpha_mach: beta side force derivative (per deg);  9 alpha(deg)-row, 13 Mach-col -->
            <independentVar lookup="row">aero/alpha-deg</independentVar>
            <independentVar lookup="column">velocities/mach</independentVar>
            <tableData>
                       0.4       0.6       0.8       0.9      0.95      1.05       1.2       1.5         2         3         6        12        24
              -3  -0.01868  -0.01815   -0.0187   -0.0204  -0.01946  -0.01667  -0.01785  -0.01782  -0.01938  -0.00895  -0.00601  -0.00562  -0.00562
               0  -0.01866   -0.0179   -0.0187   -0.0202   -0.0185    -0.017  -0.01715  -0.01654  -0.01638  -0.00792  -0.00552  -0.00515  -0.00515
               3  -0.01844   -0.0179  -0.01865  -0.01995    -0.018  -0.01675  -0.01645  -0.01584  -0.01563  -0.00757  -0.00527  -0.00477  -0.00477
               6  -0.01822   -0.0179   -0.0186   -0.0197   -0.0175   -0.0165  -0.01575  -0.01515  -0.01488  -0.00723  -0.00503   -0.0044   -0.0044
               9   -0.0181   -0.0179   -0.0187  -0.01935   -0.0175   -0.0163  -0.01525  -0.01475  -0.01446  -0.00691  -0.00488   -0.0043   -0.0043
              12  -0.01799   -0.0179   -0.0188    -0.019   -0.0175   -0.0161  -0.01475  -0.01435  -0.01405  -0.00659  -0.00473   -0.0042   -0.0042
              15   -0.0176   -0.0179  -0.01885   -0.0181   -0.0162    -0.016   -0.0147  -0.01429  -0.01358  -0.00641  -0.00465   -0.0041   -0.0041
              18  -0.01697  -0.01805   -0.0189   -0.0172   -0.0149   -0.0159  -0.01465  -0.01423  -0.01311  -0.00623  -0.00414    -0.004    -0.004
              21  -0.01697   -0.0182  -0.01825   -0.0156  -0.01317  -0.01532  -0.01469  -0.01333  -0.01231  -0.00592  -0.00403  -0.00338  -0.00338
            </tableData>
          </table>
          <property>aero/beta-deg</property>
        </product>
        <product>
          <table> <!-- cyda_vs_alpha_mach: aileron side force derivative (per deg);  9 alpha(deg)-row, 13 Mach-col -->
            <independentVar lookup="row">aero/alpha-deg</independentVar>
            <independentVar lookup="column">velocities/mach</independentVar>
            <tableData>
                       0.4       0.6       0.8       0.9      0.95      1.05       1.2       1.5        2        3         6        12        24
              -3   -0.0032  -0.00321  -0.00428   -0.0051    -0.004  -0.00214  -0.00155   -0.0006   -3e-05  0.00011  -0.00011  -0.00013  -0.00013
               0   -0.0033  -0.00333  -0.00415    -0.005    -0.004  -0.00203   -0.0011  -0.00054        0  0.00015    -8e-05    -9e-05    -9e-05
               3  -0.00355  -0.00354  -0.00403  -0.00445   -0.0037  -0.00203  -0.00105  -0.00046    9e-05  0.00021    -4e-05    -5e-05    -5e-05
               6   -0.0038  -0.00375   -0.0039   -0.0039   -0.0034  -0.00202    -0.001  -0.00038  0.00018  0.00026     1e-05    -1e-05    -1e-05
               9   -0.0039  -0.00387  -0.00385  -0.00323   -0.0023   -0.0018  -0.00112  -0.00027  0.00025  0.00032     6e-05     2e-05     2e-05
              12    -0.004    -0.004   -0.0038  -0.00255   -0.0012  -0.00158  -0.00125  -0.00015  0.00031  0.00038    0.0001     6e-05     6e-05
              15  -0.00406  -0.00403  -0.00357  -0.00215  -0.00075  -0.00149  -0.00119  -0.00015  0.00034  0.00041   0.00013     8e-05     8e-05
              18  -0.00412  -0.00405  -0.00335  -0.00175   -0.0003   -0.0014  -0.00113  -0.00015  0.00037  0.00045   0.00015    0.0001    0.0001
              21  -0.00416   -0.0041  -0.00314  -0.00215  -0.00062  -0.00134  -0.00104  -0.00015  0.00039  0.00047   0.00017   0.00012   0.00011
            </tableData>
          </table>
          <property>fcs/left-aileron-pos-deg</property>
        </product>
        <product>
          <table> <!-- cydr_vs_alpha_mach: rudder side force derivative (per deg);  9 alpha(deg)-row, 13 Mach-col -->
            <independentVar lookup="row">aero/alpha-deg</independentVar>
            <independentVar lookup="column">velocities/mach</independentVar>
            <tableData>
                      0.4      0.6      0.8      0.9     0.95     1.05      1.2      1.5        2        3        6       12       24
              -3  0.00305  0.00275   0.0021  0.00082  0.00044   0.0018  0.00165  0.00121   0.0009  0.00065   0.0004  0.00028  0.00028
               0    0.003   0.0027  0.00205  0.00085  0.00045   0.0017   0.0016   0.0012   0.0009  0.00062  0.00038  0.00026  0.00026
               3  0.00295  0.00268  0.00203   0.0009   0.0005  0.00166  0.00155  0.00116  0.00087  0.00059  0.00035  0.00023  0.00023
               6   0.0029  0.00265    0.002  0.00095  0.00055  0.00162   0.0015  0.00112  0.00084  0.00056  0.00032   0.0002   0.0002
               9  0.00283  0.00261  0.00199  0.00105  0.00062  0.00156  0.00145  0.00107  0.00079  0.00054   0.0003  0.00018  0.00018
              12  0.00275  0.00258  0.00198  0.00115   0.0007   0.0015   0.0014  0.00102  0.00075  0.00052  0.00028  0.00016  0.00016
              15  0.00268  0.00256  0.00198   0.0012  0.00066  0.00146  0.00136  0.00099  0.00072  0.00049  0.00025  0.00014  0.00014
              18  0.00262  0.00255  0.00198  0.00125  0.00063  0.00142  0.00132  0.00095   0.0007  0.00046  0.00022  0.00013  0.00013
              21  0.00261  0.00253  0.00199  0.00118  0.00056  0.00138  0.00132  0.00092  0.00072  0.00044   0.0002   0.0001   0.0001
            </tableData>
          </table>
          <property>fcs/rudder-pos-deg</property>
        </product>
      </sum>
    </function>
    <function name="ghame/aero/cll">
      <description>C_l = cllb beta + cllda da + clldr dr + (cllp p + cllr r) b/2V, body axes</description>
      <sum>
        <product>
          <table> <!-- cllb_vs_alpha_mach: dutch roll derivative (per deg);  9 alpha(deg)-row, 13 Mach-col -->
            <independentVar lookup="row">aero/alpha-deg</independentVar>
            <independentVar lookup="column">velocities/mach</independentVar>
            <tableData>
                       0.4       0.6       0.8       0.9      0.95      1.05       1.2       1.5         2         3       6       12       24
              -3  -0.00128  -0.00143  -0.00156  -0.00065  -0.00145   -0.0016  -0.00242   -0.0019  -0.00139   -0.0005  -3e-05    3e-05    3e-05
               0  -0.00121  -0.00125  -0.00129  -0.00057  -0.00115  -0.00142  -0.00195  -0.00158  -0.00122  -0.00038  -2e-05    4e-05    4e-05
               3  -0.00112  -0.00102  -0.00093  -0.00049  -0.00072  -0.00122  -0.00149  -0.00119  -0.00096  -0.00023  -3e-05    2e-05    2e-05
               6  -0.00103   -0.0008  -0.00057  -0.00041  -0.00028  -0.00102  -0.00102   -0.0008   -0.0007    -9e-05  -3e-05        0        0
               9  -0.00098  -0.00063  -0.00015   -0.0002   0.00024  -0.00083  -0.00055  -0.00046  -0.00059     2e-05  -2e-05    2e-05    2e-05
              12  -0.00094  -0.00047   0.00027     1e-05   0.00077  -0.00065    -8e-05  -0.00012  -0.00048   0.00014       0    4e-05    4e-05
              15  -0.00057     2e-05   0.00073   0.00022   0.00106  -0.00041   0.00059   0.00032  -0.00038   0.00022   1e-05    5e-05    5e-05
              18  -0.00022   0.00051   0.00117   0.00042   0.00136  -0.00018   0.00126   0.00077  -0.00028   0.00031   1e-05    6e-05    6e-05
              21     6e-05   0.00079   0.00155   0.00055   0.00164     6e-05   0.00191   0.00119  -0.00012   0.00045   3e-05  0.00011  0.00011
            </tableData>
          </table>
          <property>aero/beta-deg</property>
        </product>
        <product>
          <table> <!-- cllda_vs_alpha_mach: aileron roll control derivative (per deg);  9 alpha(deg)-row, 13 Mach-col -->
            <independentVar lookup="row">aero/alpha-deg</independentVar>
            <independentVar lookup="column">velocities/mach</independentVar>
            <tableData>
                      0.4      0.6      0.8      0.9     0.95     1.05      1.2      1.5        2        3        6       12       24
              -3  0.00227  0.00242   0.0025  0.00231  0.00195  0.00183  0.00145  0.00092  0.00068  0.00026  0.00015  0.00016  0.00016
               0  0.00231   0.0024  0.00245  0.00207  0.00195  0.00182  0.00145  0.00092  0.00068  0.00027  0.00015  0.00016  0.00016
               3  0.00235  0.00246  0.00255  0.00174  0.00194  0.00176  0.00138  0.00092  0.00068  0.00029  0.00017  0.00018  0.00018
               6   0.0024  0.00251  0.00265  0.00142  0.00192   0.0017  0.00132  0.00092  0.00068  0.00031  0.00019   0.0002   0.0002
               9  0.00246  0.00253  0.00242  0.00151  0.00176  0.00162  0.00138  0.00092  0.00069  0.00034  0.00022  0.00023  0.00023
              12  0.00253  0.00256  0.00219   0.0016   0.0016  0.00154  0.00144  0.00092   0.0007  0.00037  0.00026  0.00026  0.00026
              15  0.00256  0.00259  0.00217  0.00176  0.00163  0.00155  0.00142  0.00092  0.00072  0.00041   0.0003   0.0003   0.0003
              18  0.00259  0.00262  0.00215  0.00191  0.00165  0.00156   0.0014  0.00092  0.00074  0.00046  0.00035  0.00034  0.00034
              21   0.0026   0.0026  0.00213    0.002  0.00172  0.00156  0.00138  0.00092  0.00077  0.00051   0.0004   0.0004   0.0004
            </tableData>
          </table>
          <property>fcs/left-aileron-pos-deg</property>
        </product>
        <product>
          <table> <!-- clldr_vs_alpha_mach: rudder roll derivative (per deg);  9 alpha(deg)-row, 13 Mach-col -->
            <independentVar lookup="row">aero/alpha-deg</independentVar>
            <independentVar lookup="column">velocities/mach</independentVar>
            <tableData>
                      0.4      0.6      0.8      0.9    0.95     1.05      1.2      1.5        2        3        6     12     24
              -3  0.00051  0.00051  0.00041    7e-05   5e-05  0.00032   0.0003  0.00024   0.0002  0.00016  0.00011  7e-05  7e-05
               0  0.00051  0.00051  0.00039    7e-05   5e-05   0.0003  0.00029  0.00023  0.00018  0.00015   0.0001  7e-05  7e-05
               3   0.0005   0.0005  0.00038  0.00011   6e-05  0.00029  0.00028  0.00022  0.00017  0.00014    9e-05  6e-05  6e-05
               6  0.00049  0.00049  0.00037  0.00014   8e-05  0.00027  0.00027  0.00021  0.00016  0.00013    7e-05  5e-05  5e-05
               9  0.00048  0.00048  0.00036  0.00018   9e-05  0.00026  0.00026   0.0002  0.00015  0.00013    7e-05  4e-05  4e-05
              12  0.00046  0.00046  0.00035  0.00022  0.0001  0.00024  0.00024   0.0002  0.00014  0.00012    7e-05  4e-05  4e-05
              15  0.00045  0.00045  0.00035  0.00023   9e-05  0.00022  0.00024  0.00019  0.00013  0.00011    6e-05  3e-05  3e-05
              18  0.00045  0.00044  0.00035  0.00024   8e-05   0.0002  0.00023  0.00018  0.00013   0.0001    5e-05  2e-05  2e-05
              21  0.00043  0.00043  0.00035  0.00022   7e-05   0.0002  0.00023  0.00018  0.00012    9e-05    5e-05  2e-05  2e-05
            </tableData>
          </table>
          <property>fcs/rudder-pos-deg</property>
        </product>
        <product>
          <table> <!-- cllp_vs_alpha_mach: roll damping derivative (per rad);  9 alpha(deg)-row, 13 Mach-col -->
            <independentVar lookup="row">aero/alpha-deg</independentVar>
            <independentVar lookup="column">velocities/mach</independentVar>
            <tableData>
                       0.4       0.6       0.8       0.9      0.95      1.05       1.2       1.5         2         3         6        12        24
              -3  -0.09435  -0.09435  -0.11066  -0.10971  -0.11446  -0.12126  -0.12795  -0.12312  -0.10678  -0.08322   -0.0589  -0.04347  -0.04347
               0  -0.10059  -0.10059  -0.11301  -0.11305    -0.114  -0.12168  -0.12551   -0.1235   -0.1064   -0.0817   -0.0608  -0.04199  -0.04199
               3  -0.10651  -0.10488  -0.10488  -0.09819  -0.10526  -0.11058  -0.12016  -0.11476  -0.10678  -0.08208  -0.06118  -0.04332  -0.04332
               6  -0.11054  -0.10727   -0.1045  -0.08717   -0.0795  -0.08797   -0.1129   -0.1064   -0.1045   -0.0817   -0.0627  -0.04469  -0.04469
               9  -0.11712  -0.10872  -0.09994  -0.08189  -0.08478  -0.09416  -0.11047  -0.10564  -0.09804  -0.08094  -0.06384   -0.0475   -0.0475
              12  -0.12118  -0.11495  -0.09196  -0.08911  -0.09196  -0.09937  -0.10895   -0.1064  -0.09386  -0.08132  -0.06612  -0.05221  -0.05221
              15  -0.12627  -0.12118  -0.10108  -0.09819  -0.09625  -0.10169  -0.11126  -0.11628  -0.09234  -0.08284   -0.0684  -0.05453  -0.05453
              18  -0.13076  -0.13076  -0.11111  -0.10537  -0.09964  -0.10401  -0.12221  -0.12274  -0.09196  -0.08512  -0.07182   -0.0559   -0.0559
              21  -0.13642  -0.13315  -0.11734  -0.10587  -0.10108  -0.10442  -0.12168  -0.12198  -0.09424  -0.08664   -0.0741  -0.05533  -0.05533
            </tableData>
          </table>
          <property>velocities/p-aero-rad_sec</property>
          <property>aero/bi2vel</property>
        </product>
        <product>
          <table> <!-- cllr_vs_alpha_mach: yaw-roll damping derivative (per rad);  9 alpha(deg)-row, 13 Mach-col -->
            <independentVar lookup="row">aero/alpha-deg</independentVar>
            <independentVar lookup="column">velocities/mach</independentVar>
            <tableData>
                      0.4      0.6      0.8      0.9     0.95     1.05      1.2      1.5        2        3        6       12       24
              -3  0.04636   0.0475   0.0475  0.04598   0.0456  0.04408  0.04028   0.0323   0.0247  0.01672  0.01026   0.0095   0.0095
               0  0.05272  0.05348  0.05311  0.05139  0.05092   0.0493  0.04541  0.03724  0.02802  0.01786  0.01121  0.01045  0.01045
               3  0.05909  0.05947  0.05871  0.05681  0.05624  0.05453  0.05054  0.04218  0.03135    0.019  0.01216   0.0114   0.0114
               6  0.06545  0.06545  0.06431  0.06222  0.06156  0.05976  0.05567  0.04712  0.03467  0.02014  0.01311  0.01235  0.01235
               9  0.07182  0.07144  0.06992  0.06764  0.06688  0.06498   0.0608  0.05206    0.038  0.02128  0.01406   0.0133   0.0133
              12  0.07571  0.07496  0.07267  0.07021  0.06906  0.06688   0.0627  0.05377  0.03971  0.02214  0.01453  0.01397  0.01397
              15  0.07961  0.07847  0.07543  0.07277  0.07125  0.06878   0.0646  0.05548  0.04142  0.02299  0.01501  0.01463  0.01463
              18   0.0835  0.08198  0.07818  0.07534  0.07344  0.07068   0.0665  0.05719  0.04313  0.02385  0.01548  0.01529  0.01529
              21   0.0874   0.0855  0.08094   0.0779  0.07562  0.07258   0.0684   0.0589  0.04484   0.0247  0.01596  0.01596  0.01596
            </tableData>
          </table>
          <property>velocities/r-aero-rad_sec</property>
          <property>aero/bi2vel</property>
        </product>
      </sum>
    </function>
    <function name="ghame/aero/cm">
      <description>C_m = cm0 + cma alpha + cmde de eff + cmq q cbar/2V, body axes</description>
      <sum>
        <table> <!-- cm0_vs_alpha_mach: reference pitching coefficient;  9 alpha(deg)-row, 13 Mach-col -->
          <independentVar lookup="row">aero/alpha-deg</independentVar>
          <independentVar lookup="column">velocities/mach</independentVar>
          <tableData>
                     0.4       0.6       0.8       0.9      0.95      1.05       1.2       1.5         2         3         6        12        24
            -3  -0.00332  -0.00379  -0.00383  -0.00449  -0.00411  -0.00457  -0.00403  -0.00403  -0.00364  -0.00331  -0.00312  -0.00275  -0.00254
             0         0         0         0         0         0         0         0         0         0         0         0         0         0
             3   0.00187   0.00216   0.00263    0.0027   0.00322   0.00304   0.00347    0.0031   0.00335   0.00292     0.003   0.00267   0.00254
             6   0.00245   0.00288    0.0036   0.00375   0.00468   0.00457   0.00545   0.00512   0.00571   0.00526   0.00546   0.00507   0.00493
             9   0.00221   0.00298   0.00398   0.00454   0.00565   0.00599    0.0067   0.00699   0.00691   0.00734   0.00686   0.00721   0.00706
            12   0.00182   0.00308   0.00502   0.00562    0.0076   0.00785   0.00857   0.00912   0.00809   0.00932   0.00783   0.00895   0.00869
            15   0.00315   0.00463   0.00702   0.00757   0.01008   0.01001   0.01087   0.01121    0.0097   0.01121   0.00915   0.01075   0.01051
            18   0.01029    0.0103   0.01232    0.0108   0.01408   0.01182   0.01396   0.01241   0.01193   0.01229   0.01078   0.01203   0.01195
            21   0.00149   0.00406   0.00873   0.00846   0.01373   0.01117   0.01555   0.01229   0.01501    0.0128   0.01409   0.01349   0.01395
          </tableData>
        </table>
        <product>
          <table> <!-- cma_vs_alpha_mach: alpha pitching moment derivative (per deg);  9 alpha(deg)-row, 13 Mach-col -->
            <independentVar lookup="row">aero/alpha-deg</independentVar>
            <independentVar lookup="column">velocities/mach</independentVar>
            <tableData>
                       0.4       0.6       0.8       0.9      0.95      1.05       1.2       1.5         2         3         6        12        24
              -3  -0.00127  -0.00145  -0.00146  -0.00171  -0.00157  -0.00174  -0.00154  -0.00154  -0.00139  -0.00126  -0.00119  -0.00105  -0.00097
               0    -0.001   -0.0012  -0.00125  -0.00152  -0.00142  -0.00162  -0.00145  -0.00148  -0.00135  -0.00124  -0.00117  -0.00105  -0.00097
               3  -0.00071  -0.00082    -0.001  -0.00103  -0.00123  -0.00116  -0.00132  -0.00118  -0.00128  -0.00111  -0.00114  -0.00102  -0.00097
               6  -0.00047  -0.00055  -0.00069  -0.00071  -0.00089  -0.00087  -0.00104  -0.00097  -0.00109    -0.001  -0.00104  -0.00097  -0.00094
               9  -0.00028  -0.00038   -0.0005  -0.00058  -0.00072  -0.00076  -0.00085  -0.00089  -0.00088  -0.00093  -0.00087  -0.00092   -0.0009
              12  -0.00017  -0.00029  -0.00048  -0.00054  -0.00072  -0.00075  -0.00082  -0.00087  -0.00077  -0.00089  -0.00075  -0.00085  -0.00083
              15  -0.00024  -0.00035  -0.00054  -0.00058  -0.00077  -0.00076  -0.00083  -0.00085  -0.00074  -0.00085   -0.0007  -0.00082   -0.0008
              18  -0.00065  -0.00065  -0.00078  -0.00069  -0.00089  -0.00075  -0.00089  -0.00079  -0.00076  -0.00078  -0.00068  -0.00076  -0.00076
              21    -8e-05  -0.00022  -0.00048  -0.00046  -0.00075  -0.00061  -0.00085  -0.00067  -0.00082   -0.0007  -0.00077  -0.00073  -0.00076
            </tableData>
          </table>
          <property>aero/alpha-deg</property>
        </product>
        <product>
          <table> <!-- cmde_vs_alpha_mach: elevator pitching moment derivative (per deg);  9 alpha(deg)-row, 13 Mach-col -->
            <independentVar lookup="row">aero/alpha-deg</independentVar>
            <independentVar lookup="column">velocities/mach</independentVar>
            <tableData>
                       0.4       0.6       0.8       0.9      0.95      1.05       1.2       1.5         2       3         6        12        24
              -3  -0.00019   -0.0002  -0.00021  -0.00023  -0.00017  -0.00014  -0.00014  -0.00016  -0.00013  -9e-05  -0.00015  -0.00014  -0.00014
               0  -0.00019   -0.0002  -0.00021  -0.00023  -0.00017  -0.00014  -0.00014  -0.00016  -0.00013  -9e-05  -0.00015  -0.00014  -0.00014
               3  -0.00019   -0.0002  -0.00021  -0.00023  -0.00017  -0.00014  -0.00014  -0.00016  -0.00013  -9e-05  -0.00015  -0.00014  -0.00014
               6  -0.00019   -0.0002  -0.00021  -0.00023  -0.00017  -0.00014  -0.00014  -0.00016  -0.00013  -9e-05  -0.00014  -0.00014  -0.00014
               9  -0.00019   -0.0002  -0.00021  -0.00023  -0.00017  -0.00014  -0.00014  -0.00016  -0.00013  -9e-05  -0.00014  -0.00013  -0.00013
              12  -0.00019   -0.0002  -0.00021  -0.00023  -0.00017  -0.00014  -0.00014  -0.00016  -0.00013  -9e-05  -0.00013  -0.00012  -0.00012
              15  -0.00019   -0.0002  -0.00021  -0.00023  -0.00017  -0.00014  -0.00014  -0.00016  -0.00013  -9e-05  -0.00012  -0.00012  -0.00012
              18  -0.00018  -0.00019   -0.0002  -0.00022  -0.00016  -0.00013  -0.00012  -0.00015  -0.00012  -8e-05  -0.00012  -0.00011  -0.00011
              21  -0.00017  -0.00017  -0.00018   -0.0002  -0.00014  -0.00012  -0.00011  -0.00013  -0.00011  -7e-05  -0.00012  -0.00011  -0.00011
            </tableData>
          </table>
          <property>fcs/elevator-pos-deg</property>
          <property>ghame/mismatch/elevator-effectiveness</property>
        </product>
        <product>
          <table> <!-- cmq_vs_alpha_mach: pitch damping derivative (per rad);  9 alpha(deg)-row, 13 Mach-col -->
            <independentVar lookup="row">aero/alpha-deg</independentVar>
            <independentVar lookup="column">velocities/mach</independentVar>
            <tableData>
                     0.4     0.6     0.8     0.9    0.95    1.05     1.2   1.5     2     3     6      12      24
              -3  -2.719  -2.748      -3    -3.6  -3.503  -3.251   -3.05  -3.2  -2.4  -1.8  -1.6  -0.278  -0.278
               0  -2.737  -2.824  -3.025  -3.554  -3.581  -3.277  -3.076  -3.1  -2.4  -1.8  -1.6  -0.653  -0.653
               3  -2.769  -2.798  -3.051  -3.806  -4.466  -3.505  -3.051  -3.1  -2.4  -1.8  -1.6  -0.876  -0.876
               6  -2.764  -2.823  -3.227  -4.336  -5.396  -3.681  -3.125  -3.1  -2.4  -1.8  -1.6  -0.998  -0.998
               9  -2.711  -2.798  -3.503  -4.565  -4.157  -3.303  -3.907  -3.1  -2.4  -1.7  -1.6  -1.122  -1.122
              12  -2.938  -2.572   -3.63  -4.084  -2.874  -2.167  -3.832  -3.2  -2.4  -1.7  -1.6  -1.345  -1.345
              15  -1.717  -1.941  -3.051  -3.202  -2.093  -1.235  -1.488    -3  -2.2  -1.7  -1.6  -1.722  -1.722
              18  -1.203  -1.261  -2.521  -2.773  -1.714  -0.957  -1.008  -1.2  -1.9  -1.8  -1.6  -1.993  -1.993
              21  -1.041  -1.185  -2.344      -3  -1.841  -1.588  -1.235    -1  -1.7  -1.8  -1.6  -2.267  -2.267
            </tableData>
          </table>
          <property>velocities/q-aero-rad_sec</property>
          <property>aero/ci2vel</property>
        </product>
      </sum>
    </function>
    <function name="ghame/aero/cln">
      <description>C_n = clnb beta + clnda da + clndr dr + (clnp p + clnr r) b/2V, body axes</description>
      <sum>
        <product>
          <table> <!-- clnb_vs_alpha_mach: beta yawing moment derivative (per deg);  9 alpha(deg)-row, 13 Mach-col -->
            <independentVar lookup="row">aero/alpha-deg</independentVar>
            <independentVar lookup="column">velocities/mach</independentVar>
            <tableData>
                      0.4      0.6       0.8       0.9     0.95      1.05      1.2      1.5        2        3        6       12       24
              -3  0.00839  0.00811    0.0082   0.00788  0.00701   0.00893  0.00741  0.00762  0.00716  0.00531  0.00351  0.00258  0.00258
               0  0.00745  0.00719   0.00717   0.00713  0.00647   0.00754  0.00713  0.00694  0.00658  0.00535  0.00378  0.00279  0.00279
               3  0.00648  0.00623   0.00608   0.00629  0.00595   0.00613  0.00687  0.00617  0.00594  0.00529  0.00387  0.00287  0.00287
               6  0.00553  0.00528     0.005   0.00546  0.00542   0.00473  0.00661   0.0054  0.00531  0.00523  0.00398  0.00296  0.00296
               9   0.0046  0.00433   0.00384   0.00446  0.00457    0.0035  0.00657  0.00482   0.0048  0.00523  0.00405  0.00303  0.00303
              12  0.00367  0.00338   0.00268   0.00347  0.00371   0.00227  0.00653  0.00424  0.00428  0.00523  0.00413  0.00311  0.00311
              15  0.00271  0.00237    0.0014    0.0025  0.00285   0.00101  0.00643  0.00354  0.00365  0.00521   0.0042  0.00317  0.00317
              18  0.00175  0.00137   0.00011   0.00153    0.002  -0.00024  0.00632  0.00282  0.00302  0.00519  0.00427  0.00323  0.00323
              21   0.0001  0.00048  -0.00123  -0.00013   0.0007  -0.00246  0.00571  0.00192  0.00231  0.00514  0.00435  0.00332  0.00332
            </tableData>
          </table>
          <property>aero/beta-deg</property>
        </product>
        <product>
          <table> <!-- clnda_vs_alpha_mach: aileron yawing moment derivative (per deg);  9 alpha(deg)-row, 13 Mach-col -->
            <independentVar lookup="row">aero/alpha-deg</independentVar>
            <independentVar lookup="column">velocities/mach</independentVar>
            <tableData>
                      0.4      0.6      0.8      0.9     0.95     1.05      1.2      1.5         2         3       6      12      24
              -3  0.00043  0.00056  0.00079  0.00107  0.00101  0.00038  0.00047  0.00014    -4e-05     2e-05   1e-05       0       0
               0  0.00046   0.0006  0.00079  0.00107    0.001  0.00036  0.00034  0.00011    -5e-05    -1e-05       0       0       0
               3   0.0005  0.00063   0.0008  0.00094  0.00095  0.00035   0.0002    7e-05    -7e-05    -3e-05  -1e-05  -1e-05  -1e-05
               6  0.00055  0.00066  0.00081  0.00081   0.0009  0.00034    7e-05    2e-05    -9e-05    -5e-05  -2e-05  -2e-05  -2e-05
               9  0.00059  0.00069  0.00071  0.00073  0.00064  0.00034   0.0001        0  -0.00011    -7e-05  -4e-05  -4e-05  -4e-05
              12  0.00063  0.00072  0.00062  0.00065  0.00039  0.00034  0.00013   -3e-05  -0.00013    -9e-05  -5e-05  -5e-05  -5e-05
              15  0.00066   0.0007  0.00062  0.00046  0.00026  0.00024   0.0001   -5e-05  -0.00015   -0.0001  -7e-05  -6e-05  -6e-05
              18  0.00069  0.00068  0.00063  0.00027  0.00012  0.00014    7e-05   -8e-05  -0.00016  -0.00011  -8e-05  -7e-05  -7e-05
              21  0.00071  0.00066   0.0006  0.00033  0.00013  0.00012    3e-05  -0.0001  -0.00018  -0.00012  -9e-05  -7e-05  -7e-05
            </tableData>
          </table>
          <property>fcs/left-aileron-pos-deg</property>
        </product>
        <product>
          <table> <!-- clndr_vs_alpha_mach: rudder yawing moment derivative (per deg);  9 alpha(deg)-row, 13 Mach-col -->
            <independentVar lookup="row">aero/alpha-deg</independentVar>
            <independentVar lookup="column">velocities/mach</independentVar>
            <tableData>
                       0.4       0.6       0.8       0.9      0.95      1.05       1.2       1.5         2         3         6        12        24
              -3  -0.00093  -0.00084  -0.00057    -8e-05  -0.00012  -0.00062  -0.00053  -0.00038  -0.00027  -0.00021  -0.00015  -0.00011  -0.00011
               0  -0.00092  -0.00082  -0.00057   -0.0001  -0.00012  -0.00057  -0.00052  -0.00037  -0.00026  -0.00021  -0.00014   -0.0001   -0.0001
               3   -0.0009  -0.00079  -0.00057  -0.00017  -0.00014  -0.00054   -0.0005  -0.00036  -0.00026   -0.0002  -0.00013    -9e-05    -9e-05
               6  -0.00088  -0.00076  -0.00056  -0.00023  -0.00015   -0.0005  -0.00048  -0.00035  -0.00025   -0.0002  -0.00012    -7e-05    -7e-05
               9  -0.00085  -0.00074  -0.00056  -0.00029  -0.00018  -0.00047  -0.00045  -0.00034  -0.00024  -0.00019  -0.00011    -6e-05    -6e-05
              12  -0.00083  -0.00073  -0.00055  -0.00034   -0.0002  -0.00044  -0.00043  -0.00033  -0.00023  -0.00018   -0.0001    -5e-05    -5e-05
              15  -0.00082  -0.00072  -0.00054  -0.00034  -0.00019  -0.00043  -0.00042  -0.00032  -0.00022  -0.00017    -9e-05    -5e-05    -5e-05
              18  -0.00081  -0.00071  -0.00052  -0.00033  -0.00018  -0.00041  -0.00041   -0.0003  -0.00021  -0.00016    -8e-05    -4e-05    -4e-05
              21   -0.0008  -0.00072  -0.00051   -0.0003  -0.00016   -0.0004  -0.00041   -0.0003  -0.00019  -0.00015    -7e-05    -4e-05    -4e-05
            </tableData>
          </table>
          <property>fcs/rudder-pos-deg</property>
        </product>
        <product>
          <table> <!-- clnp_vs_alpha_mach: roll rate yawing moment derivative (per rad);  9 alpha(deg)-row, 13 Mach-col -->
            <independentVar lookup="row">aero/alpha-deg</independentVar>
            <independentVar lookup="column">velocities/mach</independentVar>
            <tableData>
                       0.4      0.6       0.8       0.9      0.95      1.05       1.2       1.5        2        3        6       12       24
              -3   0.02242  0.01311   0.01862  -0.00342  -0.00304   0.01824    0.0152   0.03363  0.04446  0.02413  0.04351   0.0171   0.0171
               0   0.01064  0.01254     0.019         0  -0.00418   0.00494    0.0038    0.0266    0.038  0.02052  0.03344   0.0114   0.0114
               3  -0.00114  0.01197   0.01938   0.00342  -0.00532  -0.00836   -0.0076   0.01957  0.03154  0.01691  0.02337   0.0057   0.0057
               6  -0.01292   0.0114   0.01976   0.00684  -0.00646  -0.02166    -0.019   0.01254  0.02508   0.0133   0.0133        0        0
               9  -0.00114  0.01045   0.01273  -0.00418  -0.02223  -0.03173  -0.00038   0.01577  0.02071  0.01197  0.00665  -0.0057  -0.0057
              12   0.01064   0.0095    0.0057   -0.0152    -0.038   -0.0418   0.01824     0.019  0.01634  0.01064        0  -0.0114  -0.0114
              15   0.02622  0.01995   0.00095   -0.0228   -0.0475  -0.05605  -0.00988   0.01102  0.01197  0.00969  -0.0171  -0.0152  -0.0152
              18    0.0418   0.0304   -0.0038   -0.0304    -0.057   -0.0703    -0.038   0.00304   0.0076  0.00874  -0.0342   -0.019   -0.019
              21   0.05738  0.04085  -0.00855    -0.038   -0.0665  -0.08455  -0.06612  -0.00494  0.00323  0.00779  -0.0513  -0.0228  -0.0228
            </tableData>
          </table>
          <property>velocities/p-aero-rad_sec</property>
          <property>aero/bi2vel</property>
        </product>
        <product>
          <table> <!-- clnr_vs_alpha_mach: yaw damping derivative (per rad);  9 alpha(deg)-row, 13 Mach-col -->
            <independentVar lookup="row">aero/alpha-deg</independentVar>
            <independentVar lookup="column">velocities/mach</independentVar>
            <tableData>
                       0.4       0.6       0.8       0.9      0.95      1.05       1.2      1.5        2         3         6        12        24
              -3  -0.10564  -0.10032  -0.10792  -0.11172  -0.11362  -0.13452  -0.16302  -0.1748  -0.1596   -0.1216   -0.0817   -0.1273   -0.1273
               0  -0.10754  -0.10108  -0.10868  -0.10868  -0.12008  -0.13718  -0.15846  -0.1748  -0.1596  -0.12236  -0.08246  -0.13566  -0.13566
               3  -0.12996  -0.10906  -0.11172  -0.10602  -0.13832  -0.14782   -0.1957  -0.1824  -0.1615   -0.1254   -0.0836  -0.14022  -0.14022
               6  -0.10108  -0.09918  -0.12008  -0.14516  -0.15466  -0.17176  -0.20634  -0.1824  -0.1615   -0.1292   -0.0855  -0.11058  -0.11058
               9  -0.10716   -0.0988  -0.12692  -0.16682  -0.15542   -0.1767  -0.19988  -0.1596  -0.1653   -0.1406   -0.0893  -0.08284  -0.08284
              12   -0.1102  -0.12008  -0.12958  -0.13756  -0.14516  -0.17024  -0.26372  -0.1596  -0.1748   -0.1539   -0.0988   -0.0779   -0.0779
              15  -0.11438  -0.12312  -0.14022  -0.32528    -0.247  -0.18278  -0.21356   -0.152  -0.1862   -0.1729    -0.114   -0.0874   -0.0874
              18  -0.11134  -0.12768  -0.16226  -0.18696  -0.20596   -0.2527  -0.32528  -0.1444  -0.2014  -0.19836   -0.1311  -0.10602  -0.10602
              21  -0.11172  -0.14402   -0.2014   -0.2432   -0.2622  -0.39102  -0.40052  -0.1444  -0.2242   -0.2318   -0.1539  -0.09918  -0.09918
            </tableData>
          </table>
          <property>velocities/r-aero-rad_sec</property>
          <property>aero/bi2vel</property>
        </product>
      </sum>
    </function>

    <axis name="X" frame="STABILITY">
      <function name="aero/force/drag-lbf">
        <description>drag qbar S C_D (positive aft)</description>
        <product> <property>ghame/aero/qbar-psf</property> <property>metrics/Sw-sqft</property> <property>ghame/aero/cd</property> </product>
      </function>
    </axis>
    <axis name="Y" frame="STABILITY">
      <function name="aero/force/side-lbf">
        <description>side force qbar S C_Y</description>
        <product> <property>ghame/aero/qbar-psf</property> <property>metrics/Sw-sqft</property> <property>ghame/aero/cy</property> </product>
      </function>
    </axis>
    <axis name="Z" frame="STABILITY">
      <function name="aero/force/lift-lbf">
        <description>lift qbar S C_L (positive up)</description>
        <product> <property>ghame/aero/qbar-psf</property> <property>metrics/Sw-sqft</property> <property>ghame/aero/cl</property> </product>
      </function>
    </axis>
    <axis name="ROLL" frame="BODY">
      <function name="aero/moment/roll-lbsft">
        <description>qbar S b C_l</description>
        <product> <property>ghame/aero/qbar-psf</property> <property>metrics/Sw-sqft</property> <property>metrics/bw-ft</property> <property>ghame/aero/cll</property> </product>
      </function>
    </axis>
    <axis name="PITCH" frame="BODY">
      <function name="aero/moment/pitch-lbsft">
        <description>qbar S cbar C_m</description>
        <product> <property>ghame/aero/qbar-psf</property> <property>metrics/Sw-sqft</property> <property>metrics/cbarw-ft</property> <property>ghame/aero/cm</property> </product>
      </function>
    </axis>
    <axis name="YAW" frame="BODY">
      <function name="aero/moment/yaw-lbsft">
        <description>qbar S b C_n</description>
        <product> <property>ghame/aero/qbar-psf</property> <property>metrics/Sw-sqft</property> <property>metrics/bw-ft</property> <property>ghame/aero/cln</property> </product>
      </function>
    </axis>
  </aerodynamics>

</fdm_config>

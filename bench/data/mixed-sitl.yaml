# A mixed fleet sized for ArduPilot SITL (`python -m mission bench sitl`): a fixed wing and a QuadPlane VTOL for
# the two large fields 700-1300 m from the base, two quadcopters for the small ones near it. Each aircraft's
# `sim:` keys are its SITL airframe's parameters (plane.parm: NAVL1_PERIOD 15, WP_RADIUS 50, ROLL_LIMIT_DEG 65;
# quadplane.parm: NAVL1_PERIOD 14, WP_RADIUS 90), eas2tas the ground speed over the airspeed those SITLs fly
# at 580 m AMSL, the fixed wing's turn_efficiency and take-off keys what SITL's plane was measured to fly
# (docs/simulation.md); the quadcopters keep the simulator's defaults, which are ArduCopter SITL's. Speeds stay inside
# the SITL airframes' AIRSPEED_MIN..AIRSPEED_MAX, the VTOL's above Q_ASSIST_SPEED 18.
name: mixed-sitl
origin: {lat: 46.4925, lon: 6.7340, alt: 520.0}
base: [0.0, 0.0]
uavs:
  - {id: Wing, airframe: fixed_wing, max_speed: 22.0, min_speed: 12.0, max_bank: 35, altitude: 80.0,
     scan_width: 90.0, landing_heading: 90, sim: {l1_period: 15, wp_radius: 50, roll_limit: 65, eas2tas: 1.056,
          turn_efficiency: 0.7, takeoff_climb: 9.5, takeoff_speed: 25.7, takeoff_accel: 5.0}}
  - {id: VTOL, airframe: vtol, max_speed: 24.0, min_speed: 14.0, max_bank: 35, altitude: 70.0,
     scan_width: 80.0, sim: {l1_period: 14, wp_radius: 90, roll_limit: 65, eas2tas: 1.056}}
  - {id: Quad-A, max_speed: 10.0, altitude: 30.0, scan_width: 35.0}
  - {id: Quad-B, max_speed: 10.0, altitude: 30.0, scan_width: 35.0}
regions:
  - id: east
    polygon: [[700, -250], [1300, -250], [1300, 150], [700, 150]]
    scan_speed: {Wing: 20.0, VTOL: 21.0}
  - id: west
    polygon: [[-1200, 200], [-700, 200], [-700, 600], [-1200, 600]]
    scan_speed: {Wing: 20.0, VTOL: 21.0}
  - id: paddock
    polygon: [[60, 80], [300, 80], [300, 260], [60, 260]]
    scan_speed: {Quad-A: 8.0, Quad-B: 8.0}
  - id: orchard
    polygon: [[-320, -260], [-90, -260], [-90, -60], [-320, -60]]
    scan_speed: {Quad-A: 8.0, Quad-B: 8.0}
  - id: garden
    polygon: [[100, -300], [300, -300], [300, -120], [100, -120]]
    scan_speed: {Quad-A: 8.0, Quad-B: 8.0}

# A fixed wing and a QuadPlane VTOL on batteries, sized for ArduPilot SITL (`python -m mission bench sitl
# bench/data/wing-sorties-sitl.yaml`): each flies its field in two sorties (8 and 7 min of flight per battery,
# 40 s reserve, a 60 s swap), each sortie a take-off, the lines it holds and its landing sequence. Each aircraft's
# `sim:` keys are its SITL airframe's parameters (plane.parm: NAVL1_PERIOD 15, WP_RADIUS 50, ROLL_LIMIT_DEG 65;
# quadplane.parm: NAVL1_PERIOD 14, WP_RADIUS 90), eas2tas the ground speed over the airspeed those SITLs fly at
# 580 m AMSL, the fixed wing's turn_efficiency and take-off keys what SITL's plane was measured to fly
# (docs/simulation.md).
name: wing-sorties-sitl
origin: {lat: 46.4925, lon: 6.7340, alt: 520.0}
base: [0.0, 0.0]
uavs:
  - {id: Wing, airframe: fixed_wing, max_speed: 22.0, min_speed: 12.0, max_bank: 35, altitude: 80.0,
     scan_width: 90.0, landing_heading: 90, endurance: 480, reserve: 40, swap_time: 60,
     sim: {l1_period: 15, wp_radius: 50, roll_limit: 65, eas2tas: 1.056, turn_efficiency: 0.7, takeoff_climb: 9.5,
          takeoff_speed: 25.7, takeoff_accel: 5.0}}
  - {id: VTOL, airframe: vtol, max_speed: 24.0, min_speed: 14.0, max_bank: 35, altitude: 70.0,
     scan_width: 80.0, endurance: 420, reserve: 40, swap_time: 60,
     sim: {l1_period: 14, wp_radius: 90, roll_limit: 65, eas2tas: 1.056}}
regions:
  - id: east
    polygon: [[700, -250], [1300, -250], [1300, 150], [700, 150]]
    scan_speed: {Wing: 20.0}
  - id: west
    polygon: [[-1200, 200], [-700, 200], [-700, 600], [-1200, 600]]
    scan_speed: {VTOL: 21.0}

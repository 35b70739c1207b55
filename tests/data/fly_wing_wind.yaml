# The survey the ArduPlane SITL wind test flies (tests/mission/fly/test_fly_wind.py): fly_wing.yaml's fixed wing
# and its field 700-1300 m east of the farm strip, in a steady 7 m/s wind from the north (0 degrees), which the
# SITL gets as SIM_WIND_SPD 7, SIM_WIND_DIR 0 (the same from 5 m up, calm at the ground; bench.sitl.wind_params).
# No landing_heading: it takes off and lands into the wind (its runway points north); its lines run east-west,
# across the wind, crabbed about 19 degrees into it at 20 m/s indicated, and its transits to and from the field
# drift with the wind. (The test flies it with the wind along its lines too: wind.from 90.)
# Its sim: keys are the SITL airframe's parameters (plane.parm: NAVL1_PERIOD 15, WP_RADIUS 50, ROLL_LIMIT_DEG 65),
# its eas2tas the ratio of true to indicated airspeed that SITL flies at 580 m AMSL, and what SITL's plane was
# measured to fly (docs/simulation.md): turns at 0.7 of a coordinated turn's rate, a full-throttle climb-out at
# 9.5 m/s speeding up to 25.7 m/s after a roll at 5 m/s^2.
name: fly-wing-wind
origin: {lat: 46.4925, lon: 6.7340, alt: 520.0}
base: [0.0, 0.0]
wind: {speed: 7.0, from: 0.0}
uavs:
  - {id: Wing, airframe: fixed_wing, max_speed: 22.0, min_speed: 12.0, max_bank: 35, altitude: 80.0,
     scan_width: 90.0, sim: {l1_period: 15, wp_radius: 50, roll_limit: 65, eas2tas: 1.056, turn_efficiency: 0.7,
          takeoff_climb: 9.5, takeoff_speed: 25.7, takeoff_accel: 5.0}}
regions:
  - id: east
    polygon: [[700, -250], [1300, -250], [1300, 150], [700, 150]]
    scan_speed: {Wing: 20.0}

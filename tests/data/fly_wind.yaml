# The survey the ArduCopter SITL wind test flies (tests/mission/fly/test_fly_wind.py): two quadcopters in a
# steady 8 m/s wind from the west (270 degrees), which their SITLs get as SIM_WIND_SPD 8, SIM_WIND_DIR 270 (the
# same from 5 m up, calm at the ground; bench.sitl.wind_params). A's field lies 140 m upwind of the base, so its
# transit out is flown into the wind at its top airspeed, about a quarter of it over the ground; B's lies 200 m
# downwind. Their max_speed is the top airspeed of ArduCopter SITL's default airframe flying into the wind; their
# lines run across the wind at 6 m/s over the ground (10 m/s through the air).
name: fly-wind
origin: {lat: 46.4925, lon: 6.7340, alt: 520.0}
base: [0.0, 0.0]
wind: {speed: 8.0, from: 270.0}
uavs:
  - {id: A, max_speed: 10.5, altitude: 20.0, scan_width: 30.0}
  - {id: B, max_speed: 10.5, altitude: 25.0, scan_width: 30.0}
regions:
  - id: west
    polygon: [[-220, -40], [-140, -40], [-140, 40], [-220, 40]]
    scan_speed: {A: 6.0}
  - id: east
    polygon: [[200, -40], [280, -40], [280, 40], [200, 40]]
    scan_speed: {B: 6.0}

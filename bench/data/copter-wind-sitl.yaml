# Two quadcopters in a steady 8 m/s wind from 250 degrees (WSW), sized for ArduCopter SITL (`python -m mission
# bench sitl bench/data/copter-wind-sitl.yaml`, or with `--wind SPEED,FROM` for another wind): `bench sitl` sets
# the same wind in the SITLs (SIM_WIND_SPD 8, SIM_WIND_DIR 250; the same from 5 m up, calm at the ground). Up-wind's
# field lies 150 m upwind of the base, so its transit out is flown into the wind at its top airspeed (2.5 m/s over
# the ground); Down-wind's lies 200 m downwind. Their max_speed is the top airspeed ArduCopter SITL's default
# airframe flies into the wind (10.5 m/s, measured: tests/mission/fly/test_fly_wind.py); their lines are flown at
# 6 m/s over the ground, 10 m/s through the air across the wind.
name: copter-wind-sitl
origin: {lat: 46.4925, lon: 6.7340, alt: 520.0}
base: [0.0, 0.0]
wind: {speed: 8.0, from: 250.0}
uavs:
  - {id: Up-wind, max_speed: 10.5, altitude: 20.0, scan_width: 30.0}
  - {id: Down-wind, max_speed: 10.5, altitude: 25.0, scan_width: 30.0}
regions:
  - id: upwind
    polygon: [[-221, -91], [-141, -91], [-141, -11], [-221, -11]]
    scan_speed: {Up-wind: 6.0}
  - id: downwind
    polygon: [[188, 28], [268, 28], [268, 108], [188, 108]]
    scan_speed: {Down-wind: 6.0}

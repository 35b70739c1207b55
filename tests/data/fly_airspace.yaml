# The survey the ArduCopter SITL airspace flight flies: two copters at one altitude, A for the east field and B
# for the one beyond it, with a shed between the base and the fields (their direct transits would cross it) and a
# mast off their way. Every leg goes round the shed; A is held back at take-off so that B, flying the same way
# round it and then over A's field, keeps 20 m across; fly uploads and enables each copter's geofence.
name: fly-airspace
origin: {lat: 46.4925, lon: 6.7340, alt: 520.0}
base: [0.0, 0.0]
uavs:
  - {id: A, max_speed: 10.0, altitude: 15.0, scan_width: 30.0}
  - {id: B, max_speed: 9.0, altitude: 15.0, scan_width: 30.0}
no_fly:
  - {id: shed, polygon: [[20, 15], [40, 15], [40, 35], [20, 35]]}
  - {id: mast, circle: {center: [-60, 60], radius: 8}}
airspace: {margin: 5, max_altitude: 60}
regions:
  - id: F1
    polygon: [[42, 36], [102, 36], [102, 88], [42, 88]]
    scan_speed: {A: 8.0}
  - id: F3
    polygon: [[140, 36], [200, 36], [200, 88], [140, 88]]
    scan_speed: {B: 7.0}

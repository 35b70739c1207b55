# The survey the ArduCopter SITL airspace flight flies: fly_sitl.yaml's first two fields for two copters, with a
# shed between the base and the east field (its direct transit would cross it) and a mast whose circle bites the
# west field. Every leg goes round them; fly uploads and enables each copter's geofence.
name: fly-airspace
origin: {lat: 46.4925, lon: 6.7340, alt: 520.0}
base: [0.0, 0.0]
uavs:
  - {id: A, max_speed: 10.0, altitude: 15.0, scan_width: 30.0}
  - {id: B, max_speed: 9.0, altitude: 20.0, scan_width: 30.0}
no_fly:
  - {id: shed, polygon: [[20, 15], [40, 15], [40, 35], [20, 35]]}
  - {id: mast, circle: {center: [-66, 88], radius: 8}}
airspace: {margin: 5, max_altitude: 60}
regions:
  - id: F1
    polygon: [[42, 36], [102, 36], [102, 88], [42, 88]]
    scan_speed: {A: 8.0, B: 7.0}
  - id: F2
    polygon: [[-96, 30], [-36, 30], [-36, 82], [-96, 82]]
    scan_speed: {A: 8.0, B: 7.0}

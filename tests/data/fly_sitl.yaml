# The survey the ArduCopter SITL flight tests fly: fly_small.yaml with its fields 60 x 52 m (two sweep lines
# each) at 0.6 of their distance from the base, so that the three autopilots fly about a quarter less (their
# CPU is most of the test suite's). Speeds stay under what the default ArduCopter SITL airframe flies.
name: fly-sitl
origin: {lat: 46.4925, lon: 6.7340, alt: 520.0}
base: [0.0, 0.0]
uavs:
  - {id: A, max_speed: 10.0, altitude: 15.0, scan_width: 30.0}
  - {id: B, max_speed: 9.0, altitude: 20.0, scan_width: 30.0}
  - {id: C, max_speed: 10.0, altitude: 25.0, scan_width: 35.0}
regions:
  - id: F1
    polygon: [[42, 36], [102, 36], [102, 88], [42, 88]]
    scan_speed: {A: 8.0, B: 7.0, C: 8.0}
  - id: F2
    polygon: [[-96, 30], [-36, 30], [-36, 82], [-96, 82]]
    scan_speed: {A: 8.0, B: 7.0, C: 8.0}
  - id: F3
    polygon: [[18, -102], [78, -102], [78, -50], [18, -50]]
    scan_speed: {A: 8.0, B: 7.0, C: 8.0}
  - id: F4
    polygon: [[-90, -78], [-30, -78], [-30, -26], [-90, -26]]
    scan_speed: {A: 8.0, B: 7.0, C: 8.0}
  - id: F5
    polygon: [[90, -24], [150, -24], [150, 28], [90, 28]]
    scan_speed: {A: 8.0, B: 7.0, C: 8.0}

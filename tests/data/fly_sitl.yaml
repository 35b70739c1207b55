# The survey the ArduCopter SITL flight tests fly: fly_small.yaml at 0.6 of its size (five 48 x 42 m fields,
# two sweep lines each, within 140 m of the base), so that the three autopilots fly about a third less (their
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
    polygon: [[42, 36], [90, 36], [90, 78], [42, 78]]
    scan_speed: {A: 8.0, B: 7.0, C: 8.0}
  - id: F2
    polygon: [[-96, 30], [-48, 30], [-48, 72], [-96, 72]]
    scan_speed: {A: 8.0, B: 7.0, C: 8.0}
  - id: F3
    polygon: [[18, -102], [66, -102], [66, -60], [18, -60]]
    scan_speed: {A: 8.0, B: 7.0, C: 8.0}
  - id: F4
    polygon: [[-90, -78], [-42, -78], [-42, -36], [-90, -36]]
    scan_speed: {A: 8.0, B: 7.0, C: 8.0}
  - id: F5
    polygon: [[90, -24], [132, -24], [132, 18], [90, 18]]
    scan_speed: {A: 8.0, B: 7.0, C: 8.0}

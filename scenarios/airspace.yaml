# Two quadcopters, two fields and the airspace around them: a school between the base and the east field (no
# flight over it at any altitude), a pylon whose circle takes a bite out of the east field (kept 15 m clear) and
# a hangar up to 35 m whose roof notches the west field. The fields are cut where the zones (with their 10 m
# margins) lie over them, and every leg between them goes round. Local east/north metres around the base.
name: airspace
origin: {lat: 46.4925, lon: 6.7340, alt: 520.0}
base: [0.0, 0.0]
uavs:
  - {id: A, max_speed: 10.0, altitude: 30.0, scan_width: 30.0}
  - {id: B, max_speed: 10.0, altitude: 40.0, scan_width: 30.0}
no_fly:
  - {id: school, polygon: [[150, -60], [230, -60], [230, 60], [150, 60]]}
  - {id: pylon, circle: {center: [400, 120], radius: 25}, margin: 15}
  - {id: hangar, polygon: [[-250, 100], [-150, 100], [-150, 200], [-250, 200]], ceiling: 35}
airspace: {margin: 10, max_altitude: 120}
regions:
  - {id: F1, polygon: [[300, -100], [500, -100], [500, 150], [300, 150]], scan_speed: {A: 8, B: 8}}
  - {id: F2, polygon: [[-400, 50], [-200, 50], [-200, 250], [-400, 250]], scan_speed: {A: 8, B: 8}}

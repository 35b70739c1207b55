# A mixed fleet over farmland in the Broye plain: a fixed wing (fast, a 110 m swath, turns on a 55 m radius
# at 20 m/s and cannot hover), a QuadPlane VTOL (takes off and lands vertically at the farm, surveys as a fixed
# wing) and two quadcopters for the small fields. The fixed wing lands along runway heading 60 (the farm
# strip); the VTOL lands vertically. Local east/north metres around the origin (the farm, the base).
name: mixed-fleet
base: [0.0, 0.0]
origin: {lat: 46.8120, lon: 6.9430, alt: 450.0}   # WGS-84 position of local (0, 0); alt m AMSL
uavs:
  - {id: Wing, airframe: fixed_wing, max_speed: 24.0, min_speed: 13.0, max_bank: 35, altitude: 120.0,
     scan_width: 110.0, climb_rate: 4.0, sink_rate: 3.0, landing_heading: 60, approach_distance: 300}
  - {id: VTOL, airframe: vtol, max_speed: 22.0, min_speed: 14.0, altitude: 100.0, scan_width: 90.0}
  - {id: Quad-A, max_speed: 14.0, altitude: 70.0, scan_width: 50.0}
  - {id: Quad-B, max_speed: 14.0, altitude: 70.0, scan_width: 50.0}
regions:
  - id: wheat-north
    polygon: [[-600, 1400], [600, 1300], [700, 2100], [-500, 2200]]
    scan_speed: {Wing: 20.0, VTOL: 18.0, Quad-A: 10.0, Quad-B: 10.0}
  - id: rapeseed-east
    polygon: [[1500, -300], [2400, -200], [2300, 700], [1400, 600]]
    scan_speed: {Wing: 20.0, VTOL: 18.0, Quad-A: 10.0, Quad-B: 10.0}
  - id: maize-south
    polygon: [[-900, -1900], [300, -2000], [400, -1300], [-800, -1200]]
    scan_speed: {Wing: 20.0, VTOL: 18.0, Quad-A: 10.0, Quad-B: 10.0}
  - id: meadow-west
    polygon: [[-2000, -300], [-1300, -400], [-1200, 300], [-1900, 400]]
    scan_speed: {Wing: 18.0, VTOL: 17.0, Quad-A: 10.0, Quad-B: 10.0}
  - id: orchard
    polygon: [[300, 300], [600, 280], [620, 550], [310, 560]]
    scan_speed: {VTOL: 15.0, Quad-A: 8.0, Quad-B: 8.0}
  - id: vineyard
    polygon: [[-500, 500], [-250, 480], [-240, 700], [-490, 720]]
    scan_speed: {Quad-A: 8.0, Quad-B: 8.0}

# The mixed fleet of mixed-fleet.yaml (a fixed wing, a QuadPlane VTOL, two quadcopters over farmland in the
# Broye plain) on a day with a south-westerly of 6-8 m/s: the plan knows the wind, so every transit and line is
# timed at its ground speed, each field's sweep direction is chosen on the time in the wind, and the fixed wing,
# given no runway heading here, takes off and lands into the wind. `plan` prints what the wind costs each UAV
# against calm air; `simulate DIR --wind 0,0` flies the same plan in calm air.
name: windy-fleet
base: [0.0, 0.0]
origin: {lat: 46.8120, lon: 6.9430, alt: 450.0}   # WGS-84 position of local (0, 0); alt m AMSL
wind:                                             # the forecast: a south-westerly
  speed: 8.0                                      # m/s above 80 m (the wing at 120, the VTOL at 100)
  from: 250                                       # degrees it blows from, clockwise from north
  layers:
    - {up_to: 80, speed: 6.0, from: 235}          # the quadcopters at 70 m
uavs:
  - {id: Wing, airframe: fixed_wing, max_speed: 24.0, min_speed: 13.0, max_bank: 35, altitude: 120.0,
     scan_width: 110.0, climb_rate: 4.0, sink_rate: 3.0, approach_distance: 300}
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

# Pastures on the rolling hills of the Emmental (Switzerland), surveyed from a farmyard by three multirotors
# flying at a constant height above the ground. The elevation model (hills.tif, a GeoTIFF in WGS-84 at about
# 25 m spacing, AMSL, 7.5 x 7 km: wide enough for ArduPilot's terrain database around the flights) is synthetic:
# rolling hills of about 90 m relief on a gentle regional slope, made with `python -m mission generate
# --terrain`'s generator, so the example needs no download. The fields lie up to
# 70 m above and below the farmyard: at a constant altitude above the base the swath would change by a factor
# of two along a line; following the ground, every sweep stays within 5 m of the UAV's altitude above it.
name: hills
origin: {lat: 46.9480, lon: 7.7460, alt: 812.0}   # the farmyard; alt m AMSL (the DEM agrees to a metre)
base: [0.0, 0.0]
terrain:
  dem: hills.tif
  follow: true        # sweeps at each UAV's altitude above the ground
  tolerance: 5.0      # m: how far above that altitude a straight leg between two waypoints may pass
  clearance: 30.0     # m: the least height above the ground of every transit
uavs:
  - {id: Scout, max_speed: 14.0, altitude: 80.0, scan_width: 60.0}
  - {id: Mapper, max_speed: 12.0, altitude: 60.0, scan_width: 45.0}
  - {id: Agri, max_speed: 10.0, altitude: 50.0, scan_width: 35.0}
regions:
  - id: ridge-pasture
    polygon: [[-1100, 500], [-500, 650], [-350, 1100], [-1050, 1150]]
    scan_speed: {Scout: 11.0, Mapper: 9.0, Agri: 7.0}
  - id: valley-meadow
    polygon: [[300, -1000], [1200, -950], [1300, -500], [450, -450]]
    scan_speed: {Scout: 11.0, Mapper: 9.0, Agri: 7.0}
  - id: east-slope
    polygon: [[900, 200], [1500, 250], [1450, 900], [1000, 850]]
    scan_speed: {Scout: 11.0, Mapper: 9.0, Agri: 7.0}
  - id: orchard
    polygon: [[-900, -900], [-400, -950], [-350, -500], [-850, -450]]
    scan_speed: {Mapper: 6.0, Agri: 5.0}

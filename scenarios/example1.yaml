# The paper's Example 1 (Sect. 3.1): one UAV U1 = <5 m/s, 30 m, 2 m> and three regions with centres
# (0, 0), (0, 50), (50, 50). The paper gives A_1 = 20 m^2 and V_11 = 1 m/s (TS_11 = 10 s); the areas and
# speeds of R2 and R3 are not given and are completed here. The base is not given either; it sits at R1's
# centre, so the first flight is zero (effective time ratio 1, docs/paper-reading.md erratum 4). The regions are tiny
# (a 2 m swath), so the UAV runs each sweep line 1 m in and out (turnaround) to round its corners outside them.
name: example1
base: [0.0, 0.0]
uavs:
  - {id: U1, max_speed: 5.0, altitude: 30.0, scan_width: 2.0, turnaround: 1.0}
regions:
  - {id: R1, center: [0.0, 0.0], area: 20.0, scan_speed: {U1: 1.0}}
  - {id: R2, center: [0.0, 50.0], area: 40.0, scan_speed: {U1: 1.0}}
  - {id: R3, center: [50.0, 50.0], area: 24.0, scan_speed: {U1: 1.2}}

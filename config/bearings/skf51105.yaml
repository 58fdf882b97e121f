# Single-direction thrust ball bearing of the 51105 size. SI units.
# For configuration: thrust, inner_ring is the shaft washer (it turns with the shaft) and
# outer_ring the housing washer; both raceway diameters are the diameter of the washers'
# groove-bottom circle (the pitch diameter).
name: SKF 51105
source: >-
  SKF catalogue 51105: bore 25 mm, outside diameter 42 mm, height 11 mm. Not published by
  SKF and ASSUMED here: 14 balls of 6.35 mm (1/4 in) on the mean diameter (25 + 42) / 2 =
  33.5 mm, groove conformity 0.54 on both washers (Harris & Kotzalas, ch. 2, thrust bearings).
configuration: thrust
rolling_element:
  kind: ball
  count: 14
  diameter: 6.35e-3
inner_ring:                      # shaft washer
  raceway_diameter: 33.5e-3
  groove_radius: 3.429e-3        # 0.54 D_w
  rim_diameter: 25.0e-3          # bore
  width: 4.0e-3                  # washer thickness
outer_ring:                      # housing washer
  raceway_diameter: 33.5e-3
  groove_radius: 3.429e-3
  rim_diameter: 42.0e-3          # outside diameter
  width: 4.0e-3
material:
  elastic_modulus: 208.0e+9
  poisson_ratio: 0.3
  density: 7810.0

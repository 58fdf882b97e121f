# NJ 305 cylindrical roller bearing, the second case study of Leturiondo et al. (paper
# Table 4 and section 4.2). SI units. The multi-body model has no roller contacts yet:
# `reb frequencies nj305` works, `reb simulate nj305` reports that rollers are not modelled.
name: NJ 305
source: >-
  Leturiondo et al., Table 4 (Z = 11, D_w = 10 mm, d_i = 34 mm, d_o = 54 mm; zero
  clearance) and section 4 (E, nu, rho). Roller length 10 mm, bore 25 mm and outside
  diameter 62 mm: NJ 305 catalogue size (bore, outside diameter); the roller length is our
  assumption (not in the paper).
configuration: radial
rolling_element:
  kind: cylindrical
  count: 11
  diameter: 10.0e-3       # D_w (m)
  length: 10.0e-3         # L_w (m), assumed
inner_ring:
  raceway_diameter: 34.0e-3
  rim_diameter: 25.0e-3   # bore
outer_ring:
  raceway_diameter: 54.0e-3
  rim_diameter: 62.0e-3   # outside diameter
material:
  elastic_modulus: 207.0e+9
  poisson_ratio: 0.3
  density: 7830.0

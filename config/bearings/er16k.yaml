# REXNORD ER16K deep-groove ball bearing (insert bearing), the first case study of
# Leturiondo et al. (paper Table 4 and section 4). SI units: m, kg, Pa, kg/m^3.
name: ER16K
source: >-
  Leturiondo et al., Table 4 (Z, D_w, d_i, d_o, r_i, r_o) and section 4 (E, nu, rho).
  Bore 1 in and outside diameter 52 mm: ER16K catalogue size. inner_ring.mass 0.5 kg:
  our assumption (ring plus shaft share), not from the paper.
configuration: radial
rolling_element:
  kind: ball
  count: 9                      # Z
  diameter: 7.94e-3             # D_w (m)
inner_ring:
  raceway_diameter: 31.38e-3    # d_i, groove bottom (m)
  groove_radius: 4.1e-3         # r_i (m)
  rim_diameter: 25.4e-3         # bore (m): 1 inch, ER16K insert bearing
  # The paper's sensor body is the inner ring fixed to the shaft; 0.5 kg is ring plus shaft
  # share (our assumption, stated: the paper gives no mass).
  mass: 0.5                     # kg
outer_ring:
  raceway_diameter: 47.26e-3    # d_o, groove bottom (m); d_o - d_i - 2 D_w = 0: no clearance
  groove_radius: 4.1e-3         # r_o (m)
  rim_diameter: 52.0e-3         # outside diameter (m)
material:                       # steel, paper section 4
  elastic_modulus: 207.0e+9     # E (Pa)
  poisson_ratio: 0.3            # nu
  density: 7830.0               # rho (kg/m^3)

"""Small rotor files (TOML text) shared by the CLI and waterfall tests."""

SMALL_TOML = """
name = "two-disk test rotor"
[operating]
lp_rpm = 3000.0
hp_rpm = 4000.0
[materials.steel]
E = 2.11e11
poisson = 0.3
rho = 7810.0
[[rotors]]
name = "LP"
elements = [
  { L = 0.2, od = 0.05, material = "steel" },
  { L = 0.2, od = 0.05, material = "steel" },
  { L = 0.2, od = 0.05, material = "steel" },
  { L = 0.2, od = 0.05, material = "steel" },
]
disks = [ { node = 2, m = 10.0, Id = 0.05, Ip = 0.1 } ]
[[rotors]]
name = "HP"
z0 = 0.2
elements = [
  { L = 0.2, od = 0.09, id = 0.07, material = "steel" },
  { L = 0.2, od = 0.09, id = 0.07, material = "steel" },
]
disks = [ { node = 1, m = 5.0, Id = 0.02, Ip = 0.04 } ]
[[bearings]]
name = "1#"
rotor = "LP"
node = 0
kxx = 1e7
kyy = 1e7
[[bearings]]
name = "2#"
rotor = "LP"
node = 4
kxx = 1e7
kyy = 1e7
[[bearings]]
name = "3#"
rotor = "HP"
node = 0
kxx = 2e7
kyy = 2e7
[[bearings]]
name = "4#"
rotor = "HP"
node = 2
kxx = 2e7
kyy = 2e7
cxx = 100.0
cyy = 100.0
"""

# the same rotors with strong mass-proportional damping (transients die in ~0.1 s)
DAMPED_TOML = SMALL_TOML.replace("[materials.steel]", "[damping]\nalpha = 60.0\n[materials.steel]")

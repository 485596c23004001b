-- SAND's lattice generation (thesis Figure 4.3): discs on a dense (hexagonal) and a regular
-- (square) lattice, with random radius and density, in a box.
--
--   sand script scripts/lattice.lua --out lattice.json --run --time 0.5

sand.material{name = "sand", density = 2650, kn = 1e5, kt = 5e4, friction = 0.5, restitution = 0.5}
sand.material{name = "steel", density = 7800, kn = 1e5, kt = 5e4, friction = 0.3, restitution = 0.5}

-- An open box 0.40 m wide and 0.40 m high.
local w, h = 0.40, 0.40
sand.polyline{name = "box", material = "steel",
              points = {{0, h}, {0, 0}, {w, 0}, {w, h}}}

-- The core's generator: radius uniform in [rmin, rmax], density uniform in
-- [density_min, density_max], drawn from ChaCha8 with the seed (the same discs as a
-- "generators" entry of a scene file with the same values).
local rmin, rmax = 0.003, 0.004
local n = sand.lattice{kind = "dense", n = 45, m = 20, x0 = rmax + 0.002, y0 = rmax + 0.001,
                       rmin = rmin, rmax = rmax, density_min = 2500, density_max = 2800,
                       material = "sand", seed = 7}
print(("dense lattice: %d discs"):format(n))

-- Above it a regular lattice whose radius and density come from Lua's own random numbers
-- (seeded, so the scene is the same each time), through rules of the site.
math.randomseed(42)
local top = sand.bounds("discs").ymax
local m = sand.lattice{kind = "regular", n = 45, m = 10, x0 = rmax + 0.002, y0 = top + rmax + 0.002,
                       rmax = rmax, material = "sand", layer = 1,
                       radius = function(i, j, x, y) return rmin + (rmax - rmin) * math.random() end,
                       density = function(i, j, x, y) return 2500 + 300 * math.random() end}
print(("regular lattice: %d discs"):format(m))

local b = sand.bounds()
print(("%d discs in [%.3f, %.3f] x [%.3f, %.3f]"):format(sand.count(), b.xmin, b.xmax, b.ymin, b.ymax))

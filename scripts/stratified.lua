-- Layered (stratified) deposits of two materials: each layer is generated on top of the
-- previous one once it has settled, alternating a sand and a clay-like material, with a
-- density that grows with depth. The layer tag of each disc records its stratum (colour the
-- GUI's discs by layer to see them).
--
--   sand script scripts/stratified.lua --out strata.json

sand.material{name = "sand", density = 2650, kn = 1e5, kt = 5e4, friction = 0.5, restitution = 0.4}
sand.material{name = "clay", density = 2000, kn = 5e4, kt = 2.5e4, friction = 0.7, restitution = 0.2,
              rolling_friction = 0.05}
sand.material{name = "steel", density = 7800, kn = 1e5, kt = 5e4, friction = 0.3, restitution = 0.5}
sand.settings{gravity = {0, -9.81}, dt_safety = 0.2}

local width = 0.30
sand.plane{name = "floor", point = {0, 0}, normal = {0, 1}, material = "steel"}
sand.segment{name = "left", a = {0, 0}, b = {0, 0.6}, material = "steel"}
sand.segment{name = "right", a = {width, 0}, b = {width, 0.6}, material = "steel"}

local layers = {
  {material = "sand", rmin = 0.0035, rmax = 0.0045, rows = 4},
  {material = "clay", rmin = 0.0025, rmax = 0.0030, rows = 5},
  {material = "sand", rmin = 0.0035, rmax = 0.0045, rows = 4},
}
local expected_top = 0.09   -- roughly where the last layer ends, for the density law

for k, layer in ipairs(layers) do
  local b = sand.bounds("discs")
  local base = b and b.ymax or 0
  local rmax = layer.rmax
  local n = math.floor((width - 2 * rmax - 0.002) / (2 * rmax))
  local rho0 = sand.materials()[layer.material].density
  local added = sand.lattice{
    kind = "dense", n = n, m = layer.rows, x0 = rmax + 0.001, y0 = base + rmax + 0.001,
    rmin = layer.rmin, rmax = rmax, material = layer.material, seed = k, layer = k - 1,
    -- Denser with depth: +10 % at the bottom of the deposit.
    density = function(i, j, x, y)
      local depth = math.max(0, expected_top - y)
      return rho0 * (1 + 0.1 * depth / expected_top)
    end,
  }
  -- Let the layer settle before the next one is laid on it.
  local r = sand.run{time = 0.15}
  print(("layer %d: %d %s discs, settled to t = %.2f s (kinetic energy %.2e J)"):format(
    k, added, layer.material, r.time, r.kinetic_energy))
end
print(("%d discs in %d layers, top at %.3f m"):format(sand.count(), #layers, sand.bounds("discs").ymax))

-- A debris-flow slope: a reservoir of two layers of discs behind a gate, released at
-- t = 0.05 s down a cubic-spline bed onto a barrier. The same set-up as
-- assets/scenes/debris_spline.json, written as a script.
--
--   sand script scripts/debris_flow.lua --out debris.json --run --time 1.0

sand.material{name = "sand", density = 2650, kn = 1e6, kt = 5e5, friction = 0.5, restitution = 0.5}
sand.material{name = "steel", density = 7800, kn = 1e6, kt = 5e5, friction = 0.3, restitution = 0.5}

-- The bed: flat under the reservoir, a slope, then a flat run-out; clamped horizontal at both
-- ends. The spline is cut into segments no farther than 0.2 mm from the curve.
sand.spline{name = "bed", material = "steel",
            points = {{-0.15, 0.35}, {-0.05, 0.35}, {0.05, 0.33}, {0.25, 0.18}, {0.45, 0.06},
                      {0.65, 0.005}, {0.8, 0.0}, {1.2, 0.0}},
            start_tangent = {1, 0}, end_tangent = {1, 0}, tolerance = 2e-4}

-- The reservoir: a back wall and a gate that is removed at t = 0.05 s.
local x_back, x_gate, y_floor, y_top = -0.15, 0.0, 0.34, 0.65
sand.segment{name = "back", a = {x_back, y_floor}, b = {x_back, y_top}, material = "steel"}
sand.segment{name = "gate", a = {x_gate, y_floor}, b = {x_gate, y_top}, material = "steel",
             to = 0.05}

-- The barrier on the run-out.
sand.segment{name = "barrier", a = {0.95, 0.0}, b = {0.95, 0.08}, material = "steel"}

-- Two layers of discs in the reservoir, tagged 0 and 1 to watch them mix.
local rmin, rmax = 0.0022, 0.003
local row = math.sqrt(3) * rmax
local y0 = 0.35 + rmax + 0.003
local total = 0
for layer = 0, 1 do
  total = total + sand.lattice{
    kind = "dense", n = 24, m = 12, x0 = x_back + rmax + 0.0005, y0 = y0 + layer * 12 * row,
    rmin = rmin, rmax = rmax, material = "sand", seed = 21 + layer, layer = layer,
    -- Keep clear of the gate: odd rows are shifted by rmax.
    keep = function(i, j, x, y) return x + rmax < x_gate - 0.0005 end,
  }
end
print(("reservoir: %d discs; bed, back wall, gate (until 0.05 s), barrier"):format(total))

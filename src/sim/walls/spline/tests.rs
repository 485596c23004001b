//! Tests of the cubic spline: interpolation, continuity, end conditions, convergence, the
//! seed's algorithm, and the linearisation's tolerance.

use super::*;
use std::f64::consts::PI;

const EPS: f64 = f64::EPSILON;

fn spec(
    points: &[DVec2],
    closed: bool,
    start: EndCondition,
    end: EndCondition,
    parametrisation: Parametrisation,
) -> SplineSpec {
    SplineSpec {
        points: points.to_vec(),
        closed,
        start,
        end,
        parametrisation,
    }
}

fn v(x: f64, y: f64) -> DVec2 {
    DVec2::new(x, y)
}

fn clamped(x: f64, y: f64) -> EndCondition {
    EndCondition::Clamped { tangent: v(x, y) }
}

/// Bounding-box diagonal of the control points: the length scale.
fn size(points: &[DVec2]) -> f64 {
    let lo = points.iter().copied().reduce(DVec2::min).unwrap();
    let hi = points.iter().copied().reduce(DVec2::max).unwrap();
    (hi - lo).length()
}

fn wavy() -> Vec<DVec2> {
    vec![
        v(0.0, 0.0),
        v(1.0, 2.0),
        v(2.5, 1.5),
        v(3.0, -1.0),
        v(5.0, 0.5),
        v(7.0, 0.25),
    ]
}

/// S-curve whose upper part overhangs (x goes back), not a function of x.
fn s_curve() -> Vec<DVec2> {
    vec![
        v(0.0, 0.0),
        v(3.0, 0.0),
        v(4.0, 1.0),
        v(3.0, 2.0),
        v(1.0, 2.0),
        v(0.0, 3.0),
        v(1.0, 4.0),
        v(4.0, 4.0),
    ]
}

fn circle_points(n: usize, r: f64, centre: DVec2) -> Vec<DVec2> {
    (0..n)
        .map(|k| {
            let a = TAU * k as f64 / n as f64;
            centre + r * v(a.cos(), a.sin())
        })
        .collect()
}

/// A varied set of splines of every kind, used by the structural tests.
fn sample_specs() -> Vec<SplineSpec> {
    let w = wavy();
    let mut specs = vec![];
    for p in [Parametrisation::Chord, Parametrisation::Centripetal] {
        specs.push(spec(
            &w,
            false,
            EndCondition::Natural,
            EndCondition::Natural,
            p,
        ));
        specs.push(spec(&w, false, clamped(1.0, 1.0), clamped(0.5, -2.0), p));
        specs.push(spec(
            &w,
            false,
            EndCondition::Natural,
            clamped(-1.0, 0.1),
            p,
        ));
        specs.push(spec(
            &s_curve(),
            false,
            clamped(1.0, 0.0),
            EndCondition::Natural,
            p,
        ));
        specs.push(spec(
            &s_curve(),
            true,
            EndCondition::Natural,
            EndCondition::Natural,
            p,
        ));
        specs.push(spec(
            &circle_points(7, 3.0, v(10.0, -4.0)),
            true,
            EndCondition::Natural,
            EndCondition::Natural,
            p,
        ));
    }
    let f = Parametrisation::FunctionOfX;
    specs.push(spec(
        &w,
        false,
        EndCondition::Natural,
        EndCondition::Natural,
        f,
    ));
    specs.push(spec(&w, false, clamped(1.0, 3.0), clamped(-2.0, 1.0), f));
    specs.push(spec(
        &w[..2],
        false,
        clamped(1.0, 3.0),
        EndCondition::Natural,
        f,
    ));
    specs
}

fn piece_end(c: &[DVec2; 4], h: f64) -> (DVec2, DVec2, DVec2) {
    (eval(c, h), eval_d1(c, h), eval_d2(c, h))
}

/// Sum of the magnitudes of the terms of P, P', P'' at s = h: the
/// natural scale of their rounding errors.
fn term_scale(c: &[DVec2; 4], h: f64) -> f64 {
    c[0].length() + h * c[1].length() + h * h * c[2].length() + h * h * h * c[3].length()
}

#[test]
fn passes_through_every_control_point() {
    // P(t_i) = P_i by construction. At s = 0 this is exact (a_i); at the
    // last knot of an open curve it is the cubic evaluated at s = h,
    // whose rounding is a few eps times the term magnitudes (a handful
    // of times the size for these shapes): 1e-12 of the size leaves
    // >100x margin.
    for sp in sample_specs() {
        let s = CubicSpline::new(&sp).unwrap();
        let scale = size(s.points()) + s.points().iter().map(|p| p.length()).fold(0.0, f64::max);
        for (i, p) in s.points().iter().enumerate() {
            let e = (s.point(s.knots()[i]) - *p).length();
            assert!(e <= 1e-12 * scale, "{sp:?} point {i} off by {e}");
        }
        if !s.is_closed() {
            let n = s.piece_count();
            let h = s.knots()[n] - s.knots()[n - 1];
            let e = (eval(&s.coefficients(n - 1), h) - s.points()[n]).length();
            assert!(e <= 1e-12 * scale, "{sp:?} last point off by {e}");
        } else {
            let (t0, tn) = s.parameter_range();
            assert_eq!(s.point(tn), s.point(t0));
        }
    }
}

#[test]
fn value_and_derivatives_continuous_at_every_knot() {
    // The equations solved are exactly continuity of P' and P'' at the
    // interior knots (P by construction of b). The Thomas solve of this
    // diagonally dominant system is backward stable, so the mismatch is
    // rounding: a few eps times the term magnitudes, times the modest
    // condition number (< 10 for these spacings). 1e-12 relative to the
    // term scale is >100x that.
    for sp in sample_specs() {
        let s = CubicSpline::new(&sp).unwrap();
        let n = s.piece_count();
        let joins: Vec<usize> = if s.is_closed() {
            (0..n).collect()
        } else {
            (1..n).collect()
        };
        for j in joins {
            let left = (j + n - 1) % n;
            let cl = s.coefficients(left);
            let cr = s.coefficients(j);
            let h = s.widths[left];
            let (p, d1, d2) = piece_end(&cl, h);
            let tol = 1e-12 * (term_scale(&cl, h) + term_scale(&cr, 0.0)) / h.min(1.0).powi(2);
            assert!((p - cr[0]).length() <= tol, "{sp:?} P jump at {j}");
            assert!((d1 - cr[1]).length() <= tol, "{sp:?} P' jump at {j}");
            assert!((d2 - 2.0 * cr[2]).length() <= tol, "{sp:?} P'' jump at {j}");
        }
    }
}

#[test]
fn closed_spline_is_periodic_at_the_seam() {
    // Periodic spline: P, P', P'' at t_n (end of the last piece) equal
    // those at t_0 (start of the first), to rounding (as above).
    for pts in [s_curve(), circle_points(5, 2.0, v(1.0, 1.0)), wavy()] {
        for p in [Parametrisation::Chord, Parametrisation::Centripetal] {
            let s = CubicSpline::new(&SplineSpec::closed(pts.clone(), p)).unwrap();
            let n = s.piece_count();
            assert_eq!(n, pts.len());
            let cl = s.coefficients(n - 1);
            let h = s.widths[n - 1];
            let (t0, _) = s.parameter_range();
            let (pe, d1e, d2e) = piece_end(&cl, h);
            let tol = 1e-12 * term_scale(&cl, h) / h.min(1.0).powi(2);
            assert!((pe - s.point(t0)).length() <= tol);
            assert!((d1e - s.first_derivative(t0)).length() <= tol);
            assert!((d2e - s.second_derivative(t0)).length() <= tol);
            // And evaluation wraps: u and u + period give the same point.
            let period = s.parameter_range().1 - t0;
            for k in 0..20 {
                let u = t0 + period * (k as f64 + 0.37) / 20.0;
                let e = (s.point(u) - s.point(u + period)).length();
                assert!(e <= 1e-12 * size(&pts) * 10.0);
            }
        }
    }
}

#[test]
fn natural_ends_have_zero_second_derivative() {
    // Natural condition: c_0 = 0 (exact, z_0 = 0, mu_0 = 0) and c_n = 0,
    // so P''(t_n) = 2c_{n-1} + 6 d_{n-1} h = 2c_n up to rounding of the
    // d formula: a few eps of max|P''|.
    for p in [
        Parametrisation::Chord,
        Parametrisation::Centripetal,
        Parametrisation::FunctionOfX,
    ] {
        let s = CubicSpline::new(&SplineSpec::open(wavy(), p)).unwrap();
        let (t0, tn) = s.parameter_range();
        let m2 = (0..s.piece_count())
            .map(|i| s.coefficients(i)[2].length() * 2.0)
            .fold(0.0, f64::max);
        assert_eq!(s.second_derivative(t0), DVec2::ZERO);
        assert!(s.second_derivative(tn).length() <= 1e-13 * m2);
    }
}

#[test]
fn clamped_ends_have_the_given_tangent() {
    // Parametric: P'(t_0) is the given direction with the documented
    // length |P_1 - P_0| / h_0 (1 for chord knots), and likewise at t_n.
    // b_0 and P'(t_n) come out of the back substitution, so they match
    // the imposed values to the rounding of the solve: 1e-12 relative.
    let pts = wavy();
    let (t_start, t_end) = (v(3.0, 4.0), v(-1.0, -0.5));
    for p in [Parametrisation::Chord, Parametrisation::Centripetal] {
        let s = CubicSpline::new(&spec(
            &pts,
            false,
            EndCondition::Clamped { tangent: t_start },
            EndCondition::Clamped { tangent: t_end },
            p,
        ))
        .unwrap();
        let n = s.piece_count();
        let (t0, tn) = s.parameter_range();
        let speed0 = (pts[1] - pts[0]).length() / s.widths[0];
        let speedn = (pts[n] - pts[n - 1]).length() / s.widths[n - 1];
        let d0 = s.first_derivative(t0);
        let dn = s.first_derivative(tn);
        assert!((d0 - t_start.normalize() * speed0).length() <= 1e-12 * speed0);
        assert!((dn - t_end.normalize() * speedn).length() <= 1e-12 * speedn);
        if p == Parametrisation::Chord {
            // length() and hypot differ by an ulp or two.
            assert!((speed0 - 1.0).abs() <= 4.0 * EPS);
        }
    }
    // FunctionOfX: F'(x_0) = ty/tx, also when the vector points left.
    let s = CubicSpline::new(&spec(
        &pts,
        false,
        clamped(-2.0, -1.0),
        clamped(4.0, -3.0),
        Parametrisation::FunctionOfX,
    ))
    .unwrap();
    let (x0, xn) = s.parameter_range();
    let n = s.piece_count();
    assert!((s.first_derivative(x0) - v(1.0, 0.5)).length() <= 1e-12);
    let dn = eval_d1(&s.coefficients(n - 1), pts[n].x - pts[n - 1].x);
    assert!((dn - v(1.0, -0.75)).length() <= 1e-12);
    assert_eq!(s.point(xn).x, xn);
}

#[test]
fn collinear_points_give_a_straight_line() {
    // Points on y = 0.5 x - 1 at uneven spacing, monotone along the line.
    // Chord knots: x(u), y(u) are affine in u at the data, and a natural
    // (or clamped-along-the-line, slope = the affine slope) spline
    // reproduces affine data exactly: every c_i is 0 up to rounding of
    // alpha_i (~eps times the values). FunctionOfX: same for y(x).
    // Centripetal knots are not affine in position, so the curve only
    // stays on the line (both coordinates are the same spline of the
    // position along it); P'' is along the line, not zero.
    let dir = v(2.0, 1.0).normalize();
    let base = v(0.0, -1.0);
    let along = [0.0, 0.3, 1.0, 1.2, 4.0, 4.5, 9.0];
    let pts: Vec<DVec2> = along.iter().map(|&a| base + a * dir).collect();
    let on_line = |p: DVec2| (p - base).perp_dot(dir).abs();
    let ends = [
        (EndCondition::Natural, EndCondition::Natural),
        (
            EndCondition::Clamped { tangent: dir },
            EndCondition::Clamped { tangent: 3.0 * dir },
        ),
    ];
    for p in [
        Parametrisation::Chord,
        Parametrisation::FunctionOfX,
        Parametrisation::Centripetal,
    ] {
        for (start, end) in ends {
            let s = CubicSpline::new(&spec(&pts, false, start, end, p)).unwrap();
            let (t0, tn) = s.parameter_range();
            for k in 0..=1000 {
                let u = t0 + (tn - t0) * k as f64 / 1000.0;
                // 1e-14 of the length 9: ~20 eps, the rounding of
                // evaluating the cubics.
                assert!(on_line(s.point(u)) <= 1e-14 * 9.0, "{p:?} off line at {u}");
                let d2 = s.second_derivative(u);
                if p == Parametrisation::Centripetal {
                    assert!(d2.perp_dot(dir).abs() <= 1e-13 * (1.0 + d2.length()));
                } else {
                    assert!(d2.length() <= 1e-13, "{p:?} P'' = {d2} at {u}");
                }
            }
        }
    }
}

/// Direct transcription of the seed's SPLINE algorithm (Fig. 4.6,
/// Burden & Faires Alg. 3.4/3.5), kept independent of the module:
/// returns (b, c, d) with c of length n + 1.
fn seed_spline(
    x: &[f64],
    a: &[f64],
    fpo: Option<f64>,
    fpn: Option<f64>,
) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = x.len() - 1;
    let h: Vec<f64> = (0..n).map(|i| x[i + 1] - x[i]).collect();
    let mut alpha = vec![0.0; n + 1];
    if let Some(fpo) = fpo {
        alpha[0] = 3.0 * (a[1] - a[0]) / h[0] - 3.0 * fpo;
    }
    if let Some(fpn) = fpn {
        alpha[n] = 3.0 * fpn - 3.0 * (a[n] - a[n - 1]) / h[n - 1];
    }
    for i in 1..n {
        alpha[i] = 3.0 / h[i] * (a[i + 1] - a[i]) - 3.0 / h[i - 1] * (a[i] - a[i - 1]);
    }
    let (mut l, mut mu, mut z) = (vec![0.0; n + 1], vec![0.0; n + 1], vec![0.0; n + 1]);
    if fpo.is_some() {
        l[0] = 2.0 * h[0];
        mu[0] = 0.5;
        z[0] = alpha[0] / l[0];
    } else {
        l[0] = 1.0;
    }
    for i in 1..n {
        l[i] = 2.0 * (x[i + 1] - x[i - 1]) - h[i - 1] * mu[i - 1];
        mu[i] = h[i] / l[i];
        z[i] = (alpha[i] - h[i - 1] * z[i - 1]) / l[i];
    }
    let mut c = vec![0.0; n + 1];
    if fpn.is_some() {
        l[n] = h[n - 1] * (2.0 - mu[n - 1]);
        z[n] = (alpha[n] - h[n - 1] * z[n - 1]) / l[n];
        c[n] = z[n];
    }
    let (mut b, mut d) = (vec![0.0; n], vec![0.0; n]);
    for j in (0..n).rev() {
        c[j] = z[j] - mu[j] * c[j + 1];
        b[j] = (a[j + 1] - a[j]) / h[j] - h[j] * (c[j + 1] + 2.0 * c[j]) / 3.0;
        d[j] = (c[j + 1] - c[j]) / (3.0 * h[j]);
    }
    (b, c, d)
}

#[test]
fn function_of_x_matches_the_seed_algorithm() {
    // Same algorithm, so only rounding differs (2 (x_{i+1} - x_{i-1})
    // versus 2 (h_{i-1} + h_i)): agreement to 1e-12 relative.
    let sets: Vec<Vec<DVec2>> = vec![
        vec![v(0.0, 1.0), v(1.0, 2.0), v(2.0, 0.0)],
        vec![
            v(-3.0, 0.5),
            v(-1.0, 2.0),
            v(0.5, 1.0),
            v(0.7, 1.1),
            v(4.0, -2.0),
            v(6.0, 0.0),
        ],
        (0..12)
            .map(|i| {
                let x = i as f64 * 0.7 + (i as f64 * 1.3).sin() * 0.2;
                v(x, (x * 1.9).cos() * 3.0 + 0.1 * x * x)
            })
            .collect(),
        vec![v(0.0, 0.0), v(2.0, 1.0)],
    ];
    let conditions = [
        (None, None),
        (Some(0.5), Some(-1.5)),
        (Some(-2.0), None),
        (None, Some(3.0)),
    ];
    for pts in &sets {
        let x: Vec<f64> = pts.iter().map(|p| p.x).collect();
        let a: Vec<f64> = pts.iter().map(|p| p.y).collect();
        for (fpo, fpn) in conditions {
            let end = |f: Option<f64>| f.map_or(EndCondition::Natural, |m| clamped(1.0, m));
            let s = CubicSpline::new(&spec(
                pts,
                false,
                end(fpo),
                end(fpn),
                Parametrisation::FunctionOfX,
            ))
            .unwrap();
            let (b, c, d) = seed_spline(&x, &a, fpo, fpn);
            let scale = b
                .iter()
                .chain(&c)
                .chain(&d)
                .chain(&a)
                .fold(1.0f64, |m, v| m.max(v.abs()));
            for j in 0..pts.len() - 1 {
                let k = s.coefficients(j);
                assert_eq!(k[0], pts[j]);
                assert_eq!([k[1].x, k[2].x, k[3].x], [1.0, 0.0, 0.0]);
                assert!((k[1].y - b[j]).abs() <= 1e-12 * scale);
                assert!((k[2].y - c[j]).abs() <= 1e-12 * scale);
                assert!((k[3].y - d[j]).abs() <= 1e-12 * scale);
                // And evaluation is y = F(x), u = x.
                let xm = 0.5 * (x[j] + x[j + 1]);
                let sm = xm - x[j];
                let f = a[j] + b[j] * sm + c[j] * sm * sm + d[j] * sm * sm * sm;
                let p = s.point(xm);
                assert_eq!(p.x, xm);
                assert!((p.y - f).abs() <= 1e-12 * scale);
            }
        }
    }
}

#[test]
fn clamped_sine_converges_at_fourth_order() {
    // Clamped cubic spline interpolation of a smooth f has
    // max|f - S| <= (5/384) h^4 max|f''''| with an O(h^4) leading term,
    // so the error ratio when h halves tends to 2^4 = 16. On [0, pi]
    // with n = 4..32 pieces the errors (1e-4 .. 2e-8) are far above
    // rounding; 40 samples per piece find each piece's maximum (the
    // error is a smooth ~quartic bump) to well under 1%.
    let errors: Vec<f64> = [4usize, 8, 16, 32]
        .iter()
        .map(|&n| {
            let h = PI / n as f64;
            let pts: Vec<DVec2> = (0..=n)
                .map(|i| v(i as f64 * h, (i as f64 * h).sin()))
                .collect();
            let s = CubicSpline::new(&spec(
                &pts,
                false,
                clamped(1.0, 1.0),  // cos 0
                clamped(1.0, -1.0), // cos pi
                Parametrisation::FunctionOfX,
            ))
            .unwrap();
            (0..=40 * n)
                .map(|k| {
                    let x = PI * k as f64 / (40 * n) as f64;
                    (s.point(x).y - x.sin()).abs()
                })
                .fold(0.0, f64::max)
        })
        .collect();
    for w in errors.windows(2) {
        let ratio = w[0] / w[1];
        assert!((12.0..=20.0).contains(&ratio), "errors {errors:?}");
    }
}

fn dist_to_segment(p: DVec2, a: DVec2, b: DVec2) -> f64 {
    let ab = b - a;
    let t = ((p - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0);
    (p - (a + t * ab)).length()
}

fn dist_to_polyline(p: DVec2, verts: &[DVec2], closed: bool) -> f64 {
    let mut d = f64::INFINITY;
    for w in verts.windows(2) {
        d = d.min(dist_to_segment(p, w[0], w[1]));
    }
    if closed {
        d = d.min(dist_to_segment(p, verts[verts.len() - 1], verts[0]));
    }
    d
}

/// Largest distance from dense curve samples (400 per piece) to the
/// polyline.
fn sampled_gap(s: &CubicSpline, verts: &[DVec2]) -> f64 {
    let mut worst: f64 = 0.0;
    for i in 0..s.piece_count() {
        let c = s.coefficients(i);
        for k in 0..=400 {
            let p = eval(&c, s.widths[i] * k as f64 / 400.0);
            worst = worst.max(dist_to_polyline(p, verts, s.is_closed()));
        }
    }
    worst
}

fn gap_test_curves() -> Vec<CubicSpline> {
    let sine: Vec<DVec2> = (0..=8)
        .map(|i| {
            let x = TAU * i as f64 / 8.0;
            v(x, x.sin())
        })
        .collect();
    vec![
        CubicSpline::new(&SplineSpec::closed(
            circle_points(8, 5.0, v(2.0, 3.0)),
            Parametrisation::Chord,
        ))
        .unwrap(),
        CubicSpline::new(&SplineSpec::open(sine, Parametrisation::FunctionOfX)).unwrap(),
        CubicSpline::new(&SplineSpec::open(s_curve(), Parametrisation::Centripetal)).unwrap(),
        CubicSpline::new(&spec(
            &s_curve(),
            false,
            clamped(0.0, 1.0),
            clamped(1.0, 1.0),
            Parametrisation::Chord,
        ))
        .unwrap(),
    ]
}

#[test]
fn max_gap_linearisation_stays_within_tolerance() {
    // The acceptance test is a rigorous bound on the gap, so the sampled
    // deviation can exceed g only by rounding of the coordinates
    // (~1e-15 of the size); allow 1e-12 of the size.
    for s in gap_test_curves() {
        let size = size(s.points());
        let mut counts = vec![];
        for rel in [1e-4, 1e-3, 1e-2] {
            let g = rel * size;
            let verts = s.linearise(Tolerance::MaxGap(g)).unwrap();
            let gap = sampled_gap(&s, &verts);
            assert!(gap <= g + 1e-12 * size, "gap {gap} > {g}");
            // Not wildly over-refined either: halving in u at least gets
            // within a factor 4 of the bound (the gap of a bisected arc
            // falls by about 4).
            assert!(gap >= g / 16.0, "gap {gap} far below {g}");
            counts.push(verts.len());
        }
        assert!(counts[0] > counts[1] && counts[1] > counts[2], "{counts:?}");
    }
}

#[test]
fn linearisation_keeps_control_points_and_closed_curves_do_not_repeat() {
    for s in gap_test_curves() {
        for tol in [Tolerance::MaxGap(1e-3), Tolerance::Curvature(0.1)] {
            let verts = s.linearise(tol).unwrap();
            let us = s.linearise_parameters(tol).unwrap();
            assert_eq!(verts.len(), us.len());
            assert!(us.windows(2).all(|w| w[0] < w[1]));
            for (i, p) in s.points().iter().enumerate() {
                let k = us.iter().position(|&u| u == s.knots()[i]).unwrap();
                assert_eq!(verts[k], *p);
            }
            assert_eq!(verts[0], s.points()[0]);
            if s.is_closed() {
                assert_ne!(verts[verts.len() - 1], verts[0]);
                assert!(*us.last().unwrap() < s.parameter_range().1);
            } else {
                assert_eq!(verts.last(), s.points().last());
            }
        }
    }
}

#[test]
fn straight_points_give_one_segment_per_interval() {
    // A straight spline has zero gap and zero turning, so no piece is
    // ever split. Also a coarse infinite tolerance gives the control
    // polygon of a curved spline.
    let pts: Vec<DVec2> = [0.0, 0.5, 2.0, 2.2, 5.0]
        .iter()
        .map(|&a| v(1.0, 2.0) + a * v(3.0, -4.0) / 5.0)
        .collect();
    for p in [Parametrisation::Chord, Parametrisation::FunctionOfX] {
        let s = CubicSpline::new(&SplineSpec::open(pts.clone(), p)).unwrap();
        for tol in [Tolerance::MaxGap(1e-9), Tolerance::Curvature(1e-6)] {
            assert_eq!(s.linearise(tol).unwrap(), pts, "{p:?} {tol:?}");
        }
    }
    let s = CubicSpline::new(&SplineSpec::open(wavy(), Parametrisation::Chord)).unwrap();
    assert_eq!(
        s.linearise(Tolerance::MaxGap(f64::INFINITY)).unwrap(),
        wavy()
    );
}

/// Turning of the tangent between two parameters, summed from dense
/// samples: a lower bound of the true total turning (a polygon of
/// tangent directions turns no more than the tangent itself).
fn sampled_turning(s: &CubicSpline, u0: f64, u1: f64) -> f64 {
    let steps = 200;
    let mut total = 0.0;
    let mut prev = s.first_derivative(u0);
    for k in 1..=steps {
        // Stay inside [u0, u1) at the end so the piece is the same one.
        let u = u0 + (u1 - u0) * (k as f64 / steps as f64).min(1.0 - 1e-12);
        let t = s.first_derivative(u);
        total += prev.perp_dot(t).atan2(prev.dot(t)).abs();
        prev = t;
    }
    total
}

#[test]
fn curvature_linearisation_bounds_turning_per_segment() {
    for s in gap_test_curves() {
        let mut counts = vec![];
        for theta in [0.02, 0.1, 0.5] {
            let mut us = s.linearise_parameters(Tolerance::Curvature(theta)).unwrap();
            if s.is_closed() {
                us.push(s.parameter_range().1);
            }
            for w in us.windows(2) {
                let t = sampled_turning(&s, w[0], w[1]);
                assert!(t <= theta * (1.0 + 1e-9), "turning {t} > {theta}");
            }
            let segments = us.len() - 1;
            if s.is_closed() {
                // A simple closed curve's tangent turns by 2 pi in total
                // (Hopf), so at least 2 pi / theta segments; bisection
                // overshoots by at most 2x plus one per piece.
                let min = (TAU / theta).ceil() as usize;
                assert!(segments >= min && segments <= 2 * min + s.piece_count());
            }
            counts.push(segments);
        }
        assert!(counts[0] > counts[1] && counts[1] > counts[2], "{counts:?}");
    }
}

#[test]
fn turning_is_exact_including_a_loop_within_one_piece() {
    // Against the dense sum: for a sub-arc of a spline piece the exact
    // turning and a 200-step tangent polygon differ by O(1/200^2).
    let s = CubicSpline::new(&SplineSpec::open(s_curve(), Parametrisation::Chord)).unwrap();
    for i in 0..s.piece_count() {
        let c = s.coefficients(i);
        let h = s.widths[i];
        let exact = turning(&c, 0.0, h);
        let k = s.knots()[i];
        let dense = sampled_turning(&s, k, k + h);
        assert!(
            (exact - dense).abs() <= 1e-3 * exact.max(1e-3),
            "{exact} vs {dense}"
        );
    }
    // A loop inside one cubic, turning by more than pi, where atan2 of
    // the end tangents alone would fold the angle (the vertex cut at
    // s = 2 avoids that): P' = (s - 2, (s - 2)^2 - 1) on s in [0, 4],
    // i.e. b = (-2, 3), c = (1/2, -2), d = (0, 1/3). P' x P'' =
    // (s-2)^2 + 1 > 0, so the tangent turns left all the way, from
    // (-2, 3) to (2, 3): the long way round, 2 pi - 2 atan(2/3) (> pi).
    // Exact to rounding of atan2: 1e-12.
    let c = [v(0.0, 0.0), v(-2.0, 3.0), v(0.5, -2.0), v(0.0, 1.0 / 3.0)];
    let exact = turning(&c, 0.0, 4.0);
    let expect = TAU - 2.0 * (2.0f64 / 3.0).atan();
    assert!((exact - expect).abs() <= 1e-12, "{exact} vs {expect}");
    // Cross-check against a dense tangent polygon (error O(1/N^2)).
    let mut dense = 0.0;
    let mut prev = eval_d1(&c, 0.0);
    for k in 1..=20000 {
        let t = eval_d1(&c, 4.0 * k as f64 / 20000.0);
        dense += prev.perp_dot(t).atan2(prev.dot(t)).abs();
        prev = t;
    }
    assert!((exact - dense).abs() <= 1e-6, "{exact} vs {dense}");
}

#[test]
fn run_turning_unfolds_the_long_way_round() {
    // From (-2, 3) to (2, 3): 2 atan(2/3) turning right (clockwise),
    // 2 pi - 2 atan(2/3) turning left. atan2 gives the former; the sign
    // of P' x P'' picks which is meant. Rounding of atan2: 1e-12.
    let (a, b) = (v(-2.0, 3.0), v(2.0, 3.0));
    let short = 2.0 * (2.0f64 / 3.0).atan();
    assert!((run_turning(a, b, -1.0) - short).abs() <= 1e-12);
    assert!((run_turning(a, b, 1.0) - (TAU - short)).abs() <= 1e-12);
    // A straight run with rounding-level angle is not unfolded.
    assert!(run_turning(v(1.0, 0.0), v(1.0, -1e-17), 1e-30) <= 1e-16);
}

/// Long for its table of bad inputs, one per error (data, not logic).
#[test]
fn bad_inputs_give_their_errors() {
    let n = EndCondition::Natural;
    let chord = Parametrisation::Chord;
    let fx = Parametrisation::FunctionOfX;
    let err = |sp: SplineSpec| CubicSpline::new(&sp).unwrap_err();
    assert_eq!(
        err(SplineSpec::open(vec![v(0.0, 0.0)], chord)),
        SplineError::TooFewPoints {
            kind: "open",
            needed: 2,
            got: 1
        }
    );
    assert!(matches!(
        err(SplineSpec::open(vec![], chord)),
        SplineError::TooFewPoints { got: 0, .. }
    ));
    assert_eq!(
        err(SplineSpec::closed(
            vec![v(0.0, 0.0), v(1.0, 0.0), v(0.0, 0.0)],
            chord
        )),
        SplineError::TooFewPoints {
            kind: "closed",
            needed: 3,
            got: 2
        }
    );
    assert_eq!(
        err(SplineSpec::open(
            vec![v(0.0, 0.0), v(1.0, 0.0), v(1.0, 0.0), v(2.0, 1.0)],
            chord
        )),
        SplineError::RepeatedPoint { index: 2 }
    );
    assert_eq!(
        err(SplineSpec::closed(
            vec![
                v(0.0, 0.0),
                v(1.0, 0.0),
                v(1.0, 1.0),
                v(0.0, 0.0),
                v(0.0, 0.0)
            ],
            chord
        )),
        SplineError::RepeatedPoint { index: 0 }
    );
    assert_eq!(
        err(SplineSpec::open(vec![v(0.0, 0.0), v(f64::NAN, 0.0)], chord)),
        SplineError::NonFinitePoint { index: 1 }
    );
    assert_eq!(
        err(SplineSpec::open(
            vec![v(0.0, f64::INFINITY), v(1.0, 0.0)],
            fx
        )),
        SplineError::NonFinitePoint { index: 0 }
    );
    assert_eq!(
        err(SplineSpec::open(
            vec![v(0.0, 0.0), v(1.0, 1.0), v(1.0, 2.0)],
            fx
        )),
        SplineError::NonIncreasingX { index: 2 }
    );
    assert_eq!(
        err(SplineSpec::open(vec![v(0.0, 0.0), v(-1.0, 1.0)], fx)),
        SplineError::NonIncreasingX { index: 1 }
    );
    assert_eq!(
        err(SplineSpec::closed(wavy(), fx)),
        SplineError::ClosedFunctionOfX
    );
    assert_eq!(
        err(SplineSpec::open(vec![v(-1e308, 0.0), v(1e308, 0.0)], chord)),
        SplineError::DegenerateKnots { index: 0 }
    );
    let w = wavy();
    assert_eq!(
        err(spec(&w, false, clamped(0.0, 0.0), n, chord)),
        SplineError::ZeroTangent {
            end: CurveEnd::Start
        }
    );
    assert_eq!(
        err(spec(&w, false, n, clamped(0.0, 0.0), fx)),
        SplineError::ZeroTangent { end: CurveEnd::End }
    );
    assert_eq!(
        err(spec(&w, false, n, clamped(f64::NAN, 1.0), chord)),
        SplineError::NonFiniteTangent { end: CurveEnd::End }
    );
    assert_eq!(
        err(spec(&w, false, clamped(0.0, 1.0), n, fx)),
        SplineError::VerticalTangent {
            end: CurveEnd::Start
        }
    );
    // Closed curves ignore end conditions, bad ones included.
    assert!(CubicSpline::new(&spec(&w, true, clamped(0.0, 0.0), n, chord)).is_ok());

    let s = CubicSpline::new(&SplineSpec::open(w, chord)).unwrap();
    for bad in [0.0, -1.0, f64::NAN, f64::NEG_INFINITY] {
        for tol in [Tolerance::MaxGap(bad), Tolerance::Curvature(bad)] {
            match s.linearise(tol) {
                Err(SplineError::InvalidTolerance { value }) => {
                    assert!(value.is_nan() || value == bad)
                }
                other => panic!("{tol:?} gave {other:?}"),
            }
        }
    }
}

#[test]
fn too_fine_a_tolerance_is_an_error_not_a_hang() {
    let s = CubicSpline::new(&SplineSpec::open(wavy(), Parametrisation::Chord)).unwrap();
    assert_eq!(
        s.linearise_impl(Tolerance::MaxGap(1e-6), 50).unwrap_err(),
        SplineError::TooManySegments { limit: 50 }
    );
    // Through the public entry point: a gap of 1e-13 of the size needs
    // about L sqrt(kappa / 8g) ~ 1e7 segments for this curve (length
    // ~12, curvature ~1), far over the cap, yet each one is only ~1e-6
    // long, well within f64 resolution: the cap is what stops it.
    assert_eq!(
        s.linearise(Tolerance::MaxGap(1e-13 * size(s.points())))
            .unwrap_err(),
        SplineError::TooManySegments {
            limit: MAX_SEGMENTS
        }
    );
    // 1e-300 is below the rounding of the coordinates: bisection runs
    // out of parameter resolution first, and says so.
    assert!(matches!(
        s.linearise(Tolerance::MaxGap(1e-300)),
        Err(SplineError::Unresolvable { .. })
    ));
}

#[test]
fn cusp_is_reported_under_the_curvature_criterion() {
    // P(s) = ((s - 1/2)^2, (s - 1/2)^3), a semicubical parabola with its
    // cusp at s = 1/2 (P' = 0 there). Built directly: interpolating
    // splines only produce cusps by accident.
    let c = [v(0.25, -0.125), v(-1.0, 0.75), v(1.0, -1.5), v(0.0, 1.0)];
    let s = CubicSpline {
        knots: vec![0.0, 1.0],
        widths: vec![1.0],
        points: vec![eval(&c, 0.0), eval(&c, 1.0)],
        coeffs: vec![c],
        closed: false,
        parametrisation: Parametrisation::Chord,
    };
    assert!(s.curvature(0.5).is_nan());
    match s.linearise(Tolerance::Curvature(0.1)) {
        Err(SplineError::Unresolvable { parameter }) => assert!((parameter - 0.5).abs() < 1e-6),
        other => panic!("{other:?}"),
    }
    // The gap criterion has no trouble with it.
    let verts = s.linearise(Tolerance::MaxGap(1e-4)).unwrap();
    assert!(sampled_gap(&s, &verts) <= 1e-4);
}

#[test]
fn curvature_matches_closed_forms() {
    // FunctionOfX: kappa = F'' / (1 + F'^2)^(3/2) (SAND's formula).
    let s = CubicSpline::new(&SplineSpec::open(wavy(), Parametrisation::FunctionOfX)).unwrap();
    for k in 0..50 {
        let x = 7.0 * k as f64 / 50.0;
        let d1 = s.first_derivative(x).y;
        let d2 = s.second_derivative(x).y;
        let expect = d2 / (1.0 + d1 * d1).powf(1.5);
        assert!((s.curvature(x) - expect).abs() <= 1e-12 * (1.0 + expect.abs()));
    }
    // A closed spline through 16 points of a circle of radius 5,
    // counter-clockwise: kappa = +1/5 up to the interpolation error,
    // O(h^2) in curvature for h = 2 pi 5/16 ~ 2: within a few percent.
    let s = CubicSpline::new(&SplineSpec::closed(
        circle_points(16, 5.0, v(0.0, 0.0)),
        Parametrisation::Chord,
    ))
    .unwrap();
    let (t0, tn) = s.parameter_range();
    for k in 0..64 {
        let u = t0 + (tn - t0) * k as f64 / 64.0;
        assert!((s.curvature(u) - 0.2).abs() <= 0.01, "{}", s.curvature(u));
    }
}

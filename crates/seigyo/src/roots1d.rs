//! One-dimensional root and extremum finders shared by the frequency-domain and time-domain code: a bracketed
//! root by the Illinois method, a maximum by golden-section search, and the bounded isolation of every zero
//! of a function whose slope can be bounded on any interval (a march in steps that a slope bound keeps
//! small, each step split until a sign change is provably the only zero or no zero is possible).

/// Refines a root of `f` bracketed in `[a, b]` (`f(a)`, `f(b)` of opposite signs) by the Illinois variant
/// of regula falsi (Dowell & Jarratt, BIT 11, 1971): superlinear, and it never leaves the bracket. Falls back
/// to bisection steps when the interpolation stalls; stops at a bracket of a few ulps.
pub(crate) fn bisect(f: &dyn Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    let mut fa = f(a);
    let mut fb = f(b);
    if fa == 0.0 {
        return a;
    }
    if fb == 0.0 {
        return b;
    }
    let mut side = 0i32;
    for it in 0..200 {
        let width = b - a;
        if width <= 4.0 * f64::EPSILON * a.abs().max(b.abs()) {
            break;
        }
        // Every 8th step is a bisection, which bounds the worst case.
        let mut m = if it % 8 == 7 {
            0.5 * (a + b)
        } else {
            (a * fb - b * fa) / (fb - fa)
        };
        if !(m > a && m < b) {
            m = 0.5 * (a + b);
        }
        let fm = f(m);
        if fm == 0.0 {
            return m;
        }
        if (fm > 0.0) == (fb > 0.0) {
            b = m;
            fb = fm;
            if side == -1 {
                fa *= 0.5;
            }
            side = -1;
        } else {
            a = m;
            fa = fm;
            if side == 1 {
                fb *= 0.5;
            }
            side = 1;
        }
    }
    if fa.abs() < fb.abs() { a } else { b }
}

/// Golden-section refinement of a maximum of `f` near `w[i]` on `[w[i-1], w[i+1]]`.
pub(crate) fn refine_peak(f: &dyn Fn(f64) -> f64, a: f64, b: f64) -> (f64, f64) {
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut a, mut b) = (a, b);
    let mut c = b - g * (b - a);
    let mut d = a + g * (b - a);
    let (mut fc, mut fd) = (f(c), f(d));
    for _ in 0..80 {
        if fc > fd {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = f(d);
        }
        if (b - a) <= 1e-12 * b {
            break;
        }
    }
    let w = 0.5 * (a + b);
    (w, f(w))
}

/// Evaluation budget of one bounded root isolation (beyond it the search keeps only sign changes and says so).
const ISOLATION_BUDGET: usize = 200_000;

/// Every zero of `g` on `[a, b]` given `|g'| <= slope(a, b)`: an interval whose bounded range excludes 0 is
/// dropped, one that may hold several zeros is halved, a sign change in a provably monotone interval is
/// refined by [`bisect`]. A tangential zero is reported where `|g|` falls below `1e-9` at the finest level.
pub(crate) fn isolate_zeros(
    g: &dyn Fn(f64) -> f64,
    slope: &dyn Fn(f64, f64) -> f64,
    a: f64,
    b: f64,
    depth: usize,
    budget: &mut usize,
    out: &mut Vec<f64>,
) {
    let (ga, gb) = (g(a), g(b));
    *budget = budget.saturating_sub(2);
    let h = b - a;
    let finest = depth >= 44 || h <= 1e-13 * b.abs() || *budget == 0;
    if ga == 0.0 {
        out.push(a);
    }
    if !(ga.is_finite() && gb.is_finite()) {
        if !finest {
            let mid = 0.5 * (a + b);
            isolate_zeros(g, slope, a, mid, depth + 1, budget, out);
            isolate_zeros(g, slope, mid, b, depth + 1, budget, out);
        }
        return;
    }
    let m = slope(a, b);
    let slack = if m.is_finite() {
        0.5 * (m * h - (gb - ga).abs()).max(0.0)
    } else {
        f64::INFINITY
    };
    let lo = ga.min(gb) - slack;
    let hi = ga.max(gb) + slack;
    if lo > 0.0 || hi < 0.0 {
        return;
    }
    let change = (ga < 0.0) != (gb < 0.0) && gb != 0.0;
    if finest {
        if change {
            out.push(bisect(g, a, b));
        } else {
            let mid = 0.5 * (a + b);
            if g(mid).abs() < 1e-9 {
                out.push(mid);
            }
        }
        return;
    }
    if change && slack == 0.0 {
        out.push(bisect(g, a, b));
        return;
    }
    let mid = 0.5 * (a + b);
    isolate_zeros(g, slope, a, mid, depth + 1, budget, out);
    isolate_zeros(g, slope, mid, b, depth + 1, budget, out);
}

/// Marches over `[lo, hi]` in steps `[l, r]` over which a function moves by at most `per_step` by its
/// slope bound (`slope(l, r)`, possibly infinite near a singular point), ending steps just short of the
/// singular points `jumps` and resuming just past them; `visit` examines each step and returns false to stop.
/// Returns the right end of the last step examined (`hi` when the march completed; less when `visit`
/// stopped it or after 1 000 000 steps).
pub(crate) fn march(
    lo: f64,
    hi: f64,
    per_step: f64,
    slope: &dyn Fn(f64, f64) -> f64,
    jumps: &[f64],
    visit: &mut dyn FnMut(f64, f64) -> bool,
) -> f64 {
    let mut l = lo;
    let mut steps = 0usize;
    while l < hi && steps < 1_000_000 {
        steps += 1;
        // a cancelled computation stops marching (its entry point returns the cancellation)
        if steps % 4096 == 0 && crate::cancel::cancelled() {
            break;
        }
        // The bound over a sub-interval is at most the bound over the interval, so `per_step / m` is
        // admissible at once; but `m` of a wide trial step that holds a nearly singular point can be
        // enormous, so the step shrinks by at most half per trial (a resonance with damping 1e-8 would
        // otherwise cut every step to 1e-16 of the frequency and stall the march).
        let mut h = (hi - l).min(l);
        for _ in 0..200 {
            let m = slope(l, l + h);
            if m * h <= per_step || h < 1e-12 * l {
                break;
            }
            h = if m.is_finite() {
                (per_step * 0.999 / m).max(0.5 * h)
            } else {
                0.5 * h
            };
        }
        let mut r = (l + h).min(hi);
        if let Some(&j) = jumps.iter().find(|&&j| j > l && j < r) {
            r = j * (1.0 - 1e-12);
        }
        if r <= l {
            r = l * (1.0 + 1e-12);
        }
        if !visit(l, r) {
            return r;
        }
        l = r;
        if let Some(&j) = jumps.iter().find(|&&j| (j - l).abs() <= 1e-11 * j) {
            l = j * (1.0 + 1e-12);
        }
    }
    l.min(hi)
}

/// Every zero of `g` on `[lo, hi]`: a [`march`] in steps over which `g` changes by at most 2, each step
/// isolated by [`isolate_zeros`]. Returns false when the evaluation budget ran out (the result then holds
/// the sign changes found).
pub(crate) fn zeros_bounded(
    g: &dyn Fn(f64) -> f64,
    slope: &dyn Fn(f64, f64) -> f64,
    lo: f64,
    hi: f64,
    jumps: &[f64],
    out: &mut Vec<f64>,
) -> bool {
    let mut budget = ISOLATION_BUDGET;
    march(lo, hi, 2.0, slope, jumps, &mut |l, r| {
        budget = budget.saturating_sub(1);
        isolate_zeros(g, slope, l, r, 0, &mut budget, out);
        budget > 0
    });
    budget > 0
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `x^3 = 2` on `[1, 2]`: the cube root of 2 to a few ulps (closed form).
    #[test]
    fn bisect_finds_a_bracketed_root_to_a_few_ulps() {
        let want = 2f64.cbrt();
        let x = bisect(&|x| x * x * x - 2.0, 1.0, 2.0);
        assert!(
            (x - want).abs() <= 4.0 * f64::EPSILON * want,
            "{x} vs {want}"
        );
        // a flat-then-steep function (Illinois steps stall on it without the bisection fallback)
        let y = bisect(
            &|x: f64| (x - 0.3).powi(9).signum() * (x - 0.3).abs().powf(0.1),
            0.0,
            1.0,
        );
        assert!((y - 0.3).abs() <= 1e-15, "{y}");
        // an end point that is a root is returned as is
        assert_eq!(bisect(&|x| x - 1.0, 1.0, 3.0), 1.0);
    }

    /// `sin` on `[1, 2]` peaks at `pi/2` with value 1 (closed form); golden-section search locates a
    /// quadratic maximum to about `sqrt(eps)` and its value to rounding.
    #[test]
    fn refine_peak_finds_a_maximum() {
        let (w, v) = refine_peak(&f64::sin, 1.0, 2.0);
        assert!((w - std::f64::consts::FRAC_PI_2).abs() < 1e-7, "{w}");
        assert!((v - 1.0).abs() < 1e-14, "{v}");
    }

    /// `sin x` on `[0.5, 20]` with `|sin'| <= 1`: exactly the zeros `k pi`, `k = 1..6` (closed form).
    #[test]
    fn zeros_bounded_finds_every_zero_and_no_other() {
        let mut out = Vec::new();
        assert!(zeros_bounded(
            &f64::sin,
            &|_, _| 1.0,
            0.5,
            20.0,
            &[],
            &mut out
        ));
        out.sort_by(f64::total_cmp);
        out.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
        assert_eq!(out.len(), 6, "{out:?}");
        for (k, x) in out.iter().enumerate() {
            let want = (k + 1) as f64 * std::f64::consts::PI;
            assert!((x - want).abs() < 1e-13 * want, "{x} vs {want}");
        }
    }

    /// Two zeros 1e-3 apart, `(x - 1)(x - 1.001)` on `[0.5, 2]`: the end values have the same sign, so only
    /// the slope bound `|g'| <= |2x - 2.001|` (its maximum over the interval) can show that two zeros hide
    /// there; both are found.
    #[test]
    fn isolate_zeros_separates_close_zeros() {
        let g = |x: f64| (x - 1.0) * (x - 1.001);
        let slope = |a: f64, b: f64| (2.0 * a - 2.001).abs().max((2.0 * b - 2.001).abs());
        let mut budget = ISOLATION_BUDGET;
        let mut out = Vec::new();
        isolate_zeros(&g, &slope, 0.5, 2.0, 0, &mut budget, &mut out);
        out.sort_by(f64::total_cmp);
        assert_eq!(out.len(), 2, "{out:?}");
        assert!(
            (out[0] - 1.0).abs() < 1e-14 && (out[1] - 1.001).abs() < 1e-14,
            "{out:?}"
        );
    }

    /// The march covers `[lo, hi]` with contiguous steps that the slope bound keeps within `per_step`, and
    /// stops just short of a jump and resumes just past it.
    #[test]
    fn march_covers_the_range_in_admissible_steps() {
        let slope = |a: f64, b: f64| 1.0 / a.min(b).max(1e-300); // |f'| <= 1/x, like ln x
        let mut steps: Vec<(f64, f64)> = Vec::new();
        let end = march(1e-3, 1e3, 0.5, &slope, &[2.0], &mut |l, r| {
            steps.push((l, r));
            true
        });
        assert_eq!(end, 1e3);
        assert_eq!(steps[0].0, 1e-3);
        for w in steps.windows(2) {
            // contiguous, apart from the jump at 2 (the march steps over 2e-12 of it)
            assert!(w[1].0 == w[0].1 || (w[0].1 < 2.0 && w[1].0 > 2.0 && w[1].0 - w[0].1 < 1e-11));
        }
        for &(l, r) in &steps {
            assert!(slope(l, r) * (r - l) <= 0.5 * (1.0 + 1e-12) && !(l < 2.0 && r > 2.0));
        }
        assert!((steps.last().unwrap().1 - 1e3).abs() < 1e-9);
    }

    /// A nearly singular point (a resonance with damping 1e-8 at 2e-8, slope bound `1/(a + gap)`) inside
    /// wide trial steps: the march must not cut every step to the tiny scale `a` (it once did: a million
    /// steps of 1e-16 and a stalled search). A few hundred steps suffice.
    #[test]
    fn march_does_not_stall_near_a_resonance() {
        let (x0, a) = (2e-8, 3.5e-16);
        let slope = |l: f64, r: f64| {
            let gap = if x0 < l {
                l - x0
            } else if x0 > r {
                x0 - r
            } else {
                0.0
            };
            1.0 / (a + gap)
        };
        let mut n = 0usize;
        let end = march(1e-11, 1.0, 1.0, &slope, &[], &mut |_, _| {
            n += 1;
            true
        });
        assert_eq!(end, 1.0);
        assert!(n < 1_000, "{n} steps");
    }
}

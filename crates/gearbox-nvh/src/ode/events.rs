//! Root location on the dense output: the Illinois variant of regula falsi (as in diffsol),
//! superlinear and safe because the bracket always shrinks.

/// Find where `f` (continuous on `[a, b]`, with `f(a) > 0` differing from `f(b) > 0`) changes
/// side, to a bracket width `tol`. Returns the bracket end on `b`'s side, so the state there is
/// already in the new region.
pub fn illinois(mut f: impl FnMut(f64) -> f64, a: f64, fa: f64, b: f64, fb: f64, tol: f64) -> f64 {
    let (mut a, mut fa, mut b, mut fb) = (a, fa, b, fb);
    let side_b = fb > 0.0;
    let mut last = 0i8;
    for _ in 0..200 {
        if b - a <= tol {
            break;
        }
        let mut c = (a * fb - b * fa) / (fb - fa);
        if !(c > a && c < b) {
            c = 0.5 * (a + b);
        }
        let fc = f(c);
        if (fc > 0.0) == side_b {
            b = c;
            fb = fc;
            if last == -1 {
                fa *= 0.5;
            }
            last = -1;
        } else {
            a = c;
            fa = fc;
            if last == 1 {
                fb *= 0.5;
            }
            last = 1;
        }
    }
    b
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_a_root_to_tolerance() {
        let f = |x: f64| x.cos() - x; // root 0.7390851332151607
        let r = illinois(f, 0.0, f(0.0), 1.0, f(1.0), 1e-14);
        assert!((r - 0.739_085_133_215_160_7).abs() < 2e-14);
        assert!(f(r) <= 0.0);
    }
}

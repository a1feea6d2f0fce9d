//! The colour map of every figure and of the explorer's heatmaps: viridis, sampled at 9
//! points and interpolated linearly, and its 256-colour form for terminals.

/// Viridis, sampled at 9 points.
const VIRIDIS: [(u8, u8, u8); 9] = [
    (68, 1, 84),
    (71, 44, 122),
    (59, 81, 139),
    (44, 113, 142),
    (33, 144, 141),
    (39, 173, 129),
    (92, 200, 99),
    (170, 220, 50),
    (253, 231, 37),
];

/// `t` clamped to [0, 1], 0 when it is not finite.
fn unit(t: f32) -> f32 {
    if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    }
}

/// Viridis at `t` in [0, 1] (clamped; 0 when not finite), as (r, g, b).
pub fn viridis(t: f32) -> (u8, u8, u8) {
    let x = unit(t) * (VIRIDIS.len() - 1) as f32;
    let i = (x.floor() as usize).min(VIRIDIS.len() - 2);
    let f = x - i as f32;
    let lerp = |a: u8, b: u8| (f32::from(a) + (f32::from(b) - f32::from(a)) * f).round() as u8;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    (lerp(a.0, b.0), lerp(a.1, b.1), lerp(a.2, b.2))
}

/// Viridis in the xterm 256-colour cube: the nearest cube colour of each of 12 samples,
/// chosen so that the luminance only grows (the plain nearest colours fall from 98 to 78
/// between t ≈ 0.33 and 0.38, a contour the data do not have).
const VIRIDIS_256: [u8; 12] = [53, 54, 60, 61, 30, 31, 36, 72, 77, 113, 184, 220];

/// The 256-colour palette index of viridis at `t` in [0, 1]: 12 cube colours whose
/// luminance only grows.
pub fn viridis_256(t: f32) -> u8 {
    let n = VIRIDIS_256.len();
    VIRIDIS_256[((unit(t) * n as f32) as usize).min(n - 1)]
}

/// A colour as an SVG paint, `rgb(r,g,b)`.
pub fn rgb((r, g, b): (u8, u8, u8)) -> String {
    format!("rgb({r},{g},{b})")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn viridis_runs_from_purple_to_yellow_and_survives_bad_input() {
        assert_eq!(viridis(0.0), (68, 1, 84));
        assert_eq!(viridis(0.5), (33, 144, 141));
        assert_eq!(viridis(1.0), (253, 231, 37));
        assert_eq!(viridis(f32::NAN), viridis(0.0));
        assert_eq!(viridis(7.0), viridis(1.0));
        assert_eq!((viridis_256(0.0), viridis_256(1.0)), (53, 220));
        assert_eq!(rgb((1, 2, 3)), "rgb(1,2,3)");
    }
}

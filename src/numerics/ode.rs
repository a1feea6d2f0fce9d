//! Ordinary differential equations dy/dt = f(y): the classical fourth-order Runge–Kutta
//! method, for any state that adds and scales like a vector (`f64`, nalgebra's vectors).

use std::ops::{Add, Mul};

/// One step of the classical fourth-order Runge–Kutta method for dy/dt = f(y): y(t + h)
/// from y(t) = `y`.
pub fn rk4_step<Y>(f: impl Fn(Y) -> Y, y: Y, h: f64) -> Y
where
    Y: Copy + Add<Output = Y> + Mul<f64, Output = Y>,
{
    let k1 = f(y);
    let k2 = f(y + k1 * (0.5 * h));
    let k3 = f(y + k2 * (0.5 * h));
    let k4 = f(y + k3 * h);
    y + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0)
}

/// y(t_end) of dy/dt = f(y), y(0) = `y0`, by `steps` equal [`rk4_step`]s (at least one).
pub fn rk4<Y>(f: impl Fn(Y) -> Y, y0: Y, t_end: f64, steps: u64) -> Y
where
    Y: Copy + Add<Output = Y> + Mul<f64, Output = Y>,
{
    let steps = steps.max(1);
    let h = t_end / steps as f64;
    (0..steps).fold(y0, |y, _| rk4_step(&f, y, h))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rk4_is_fourth_order_on_exponential_decay() {
        let exact = (-1.0f64).exp();
        let err = |n| (rk4(|y: f64| -y, 1.0, 1.0, n) - exact).abs();
        let order = (err(10) / err(20)).log2();
        assert!((order - 4.0).abs() < 0.1, "{order}");
        let v = rk4(
            |y: nalgebra::Vector2<f64>| -y,
            nalgebra::Vector2::new(1.0, 2.0),
            1.0,
            100,
        );
        assert!((v[1] - 2.0 * exact).abs() < 1e-9);
    }
}

//! A generic ordinary differential equation interface and the classic 4th-order Runge-Kutta step.
//!
//! The seed integrates its car with the Runge-Kutta solver of Palmer's *Physics for Game
//! Programmers*; this is the same method, written for a fixed-size `nalgebra` state vector.

use nalgebra::SVector;

/// A first-order system `dy/dt = f(t, y)` with an `N`-dimensional state.
pub trait Ode<const N: usize> {
    /// The right-hand side `f(t, y)`.
    fn derivatives(&self, t: f64, y: &SVector<f64, N>) -> SVector<f64, N>;
}

/// Any `Fn(t, &y) -> dy/dt` closure is an [`Ode`].
impl<const N: usize, F> Ode<N> for F
where
    F: Fn(f64, &SVector<f64, N>) -> SVector<f64, N>,
{
    #[inline(always)]
    fn derivatives(&self, t: f64, y: &SVector<f64, N>) -> SVector<f64, N> {
        self(t, y)
    }
}

/// Advances `y` from `t` to `t + h` with one classic Runge-Kutta step:
///
/// k1 = f(t, y), k2 = f(t + h/2, y + h/2·k1), k3 = f(t + h/2, y + h/2·k2), k4 = f(t + h, y + h·k3),
/// y(t + h) = y + h/6·(k1 + 2k2 + 2k3 + k4).
///
/// Its local error is O(h⁵), its global error O(h⁴).
#[inline]
pub fn rk4_step<const N: usize, O: Ode<N> + ?Sized>(
    ode: &O,
    t: f64,
    y: &SVector<f64, N>,
    h: f64,
) -> SVector<f64, N> {
    let half = 0.5 * h;
    let k1 = ode.derivatives(t, y);
    let k2 = ode.derivatives(t + half, &(y + k1 * half));
    let k3 = ode.derivatives(t + half, &(y + k2 * half));
    let k4 = ode.derivatives(t + h, &(y + k3 * h));
    y + (k1 + (k2 + k3) * 2.0 + k4) * (h / 6.0)
}

#[cfg(test)]
#[allow(clippy::disallowed_methods)] // exact solutions from the platform's functions
mod tests {
    use super::*;
    use nalgebra::Vector1;

    /// dy/dt = y·cos t has the exact solution y = exp(sin t) for y(0) = 1.
    fn global_error(steps: usize) -> f64 {
        let t_end = 3.0;
        let h = t_end / steps as f64;
        let f = |t: f64, y: &Vector1<f64>| Vector1::new(y[0] * t.cos());
        let mut y = Vector1::new(1.0);
        for i in 0..steps {
            y = rk4_step(&f, i as f64 * h, &y, h);
        }
        (y[0] - t_end.sin().exp()).abs()
    }

    #[test]
    fn halving_the_step_divides_the_global_error_by_about_sixteen() {
        for steps in [20, 40, 80] {
            let ratio = global_error(steps) / global_error(steps * 2);
            assert!(
                (13.0..19.0).contains(&ratio),
                "error ratio {ratio} for {steps} → {} steps is not ≈16",
                steps * 2
            );
        }
    }

    #[test]
    fn a_linear_ode_is_integrated_exactly_to_fourth_order_terms() {
        // dy/dt = -y: one step multiplies by 1 - h + h²/2 - h³/6 + h⁴/24 exactly.
        let f = |_t: f64, y: &Vector1<f64>| -*y;
        let h = 0.1;
        let y = rk4_step(&f, 0.0, &Vector1::new(1.0), h);
        let taylor = 1.0 - h + h * h / 2.0 - h.powi(3) / 6.0 + h.powi(4) / 24.0;
        assert!((y[0] - taylor).abs() < 1e-15);
    }
}

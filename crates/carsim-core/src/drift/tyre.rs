//! Pacejka's Magic Formula tyre with pure and combined slip, as CommonRoad's vehicle models
//! use it (turn slip neglected, every scaling factor 1): `vehiclemodels/utils/tire_model.py`
//! of the `commonroad-vehicle-models` package, 3.0.2, followed operation for operation.

use serde::{Deserialize, Serialize};

use crate::math::{atan, cos, sin};

/// The Magic Formula's coefficients (CommonRoad's names; the set of its document's Table 7 is
/// [`PacejkaTyre::commonroad`]).
#[allow(missing_docs)] // the coefficients are Pacejka's, named as in the literature
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PacejkaTyre {
    pub p_cx1: f64,
    pub p_dx1: f64,
    pub p_dx3: f64,
    pub p_ex1: f64,
    pub p_kx1: f64,
    pub p_hx1: f64,
    pub p_vx1: f64,
    pub r_bx1: f64,
    pub r_bx2: f64,
    pub r_cx1: f64,
    pub r_ex1: f64,
    pub r_hx1: f64,
    pub p_cy1: f64,
    pub p_dy1: f64,
    pub p_dy3: f64,
    pub p_ey1: f64,
    pub p_ky1: f64,
    pub p_hy1: f64,
    pub p_hy3: f64,
    pub p_vy1: f64,
    pub p_vy3: f64,
    pub r_by1: f64,
    pub r_by2: f64,
    pub r_by3: f64,
    pub r_cy1: f64,
    pub r_ey1: f64,
    pub r_hy1: f64,
    pub r_vy1: f64,
    pub r_vy3: f64,
    pub r_vy4: f64,
    pub r_vy5: f64,
    pub r_vy6: f64,
}

impl Default for PacejkaTyre {
    fn default() -> Self {
        PacejkaTyre::commonroad()
    }
}

impl PacejkaTyre {
    /// CommonRoad's tyre parameter set (from the ADAMS handbook; its `parameters_tire.yaml`).
    pub fn commonroad() -> Self {
        PacejkaTyre {
            p_cx1: 1.6411,
            p_dx1: 1.1739,
            p_dx3: 0.0,
            p_ex1: 0.46403,
            p_kx1: 22.303,
            p_hx1: 0.0012297,
            p_vx1: -8.8098e-06,
            r_bx1: 13.276,
            r_bx2: -13.778,
            r_cx1: 1.2568,
            r_ex1: 0.65225,
            r_hx1: 0.0050722,
            p_cy1: 1.3507,
            p_dy1: 1.0489,
            p_dy3: -2.8821,
            p_ey1: -0.0074722,
            p_ky1: -21.92,
            p_hy1: 0.0026747,
            p_hy3: 0.031415,
            p_vy1: 0.037318,
            p_vy3: -0.32931,
            r_by1: 7.1433,
            r_by2: 9.1916,
            r_by3: -0.027856,
            r_cy1: 1.0719,
            r_ey1: -0.27572,
            r_hy1: 5.7448e-06,
            r_vy1: -0.027825,
            r_vy3: -0.27568,
            r_vy4: 12.12,
            r_vy5: 1.9,
            r_vy6: -10.704,
        }
    }

    /// Whether these are CommonRoad's coefficients, bit for bit.
    pub fn is_commonroad(&self) -> bool {
        let theirs = PacejkaTyre::commonroad().coefficients();
        self.coefficients()
            .iter()
            .zip(theirs.iter())
            .all(|(a, b)| a.1.to_bits() == b.1.to_bits())
    }

    /// Every coefficient with its name, in the struct's order.
    pub fn coefficients(&self) -> [(&'static str, f64); 32] {
        [
            ("p_cx1", self.p_cx1),
            ("p_dx1", self.p_dx1),
            ("p_dx3", self.p_dx3),
            ("p_ex1", self.p_ex1),
            ("p_kx1", self.p_kx1),
            ("p_hx1", self.p_hx1),
            ("p_vx1", self.p_vx1),
            ("r_bx1", self.r_bx1),
            ("r_bx2", self.r_bx2),
            ("r_cx1", self.r_cx1),
            ("r_ex1", self.r_ex1),
            ("r_hx1", self.r_hx1),
            ("p_cy1", self.p_cy1),
            ("p_dy1", self.p_dy1),
            ("p_dy3", self.p_dy3),
            ("p_ey1", self.p_ey1),
            ("p_ky1", self.p_ky1),
            ("p_hy1", self.p_hy1),
            ("p_hy3", self.p_hy3),
            ("p_vy1", self.p_vy1),
            ("p_vy3", self.p_vy3),
            ("r_by1", self.r_by1),
            ("r_by2", self.r_by2),
            ("r_by3", self.r_by3),
            ("r_cy1", self.r_cy1),
            ("r_ey1", self.r_ey1),
            ("r_hy1", self.r_hy1),
            ("r_vy1", self.r_vy1),
            ("r_vy3", self.r_vy3),
            ("r_vy4", self.r_vy4),
            ("r_vy5", self.r_vy5),
            ("r_vy6", self.r_vy6),
        ]
    }

    /// The longitudinal force of pure slip `kappa` at camber `gamma` under load `f_z`, N.
    /// (As CommonRoad writes it, the vertical shift `S_vx` sits inside the sine: carsim
    /// follows the reference, whose value this must equal.)
    pub fn longitudinal(&self, kappa: f64, gamma: f64, f_z: f64) -> f64 {
        let kappa = -kappa;
        let s_hx = self.p_hx1;
        let s_vx = f_z * self.p_vx1;
        let kappa_x = kappa + s_hx;
        let mu_x = self.p_dx1 * (1.0 - self.p_dx3 * gamma * gamma);
        let c_x = self.p_cx1;
        let d_x = mu_x * f_z;
        let e_x = self.p_ex1;
        let k_x = f_z * self.p_kx1;
        let b_x = k_x / (c_x * d_x);
        d_x * sin(c_x * atan(b_x * kappa_x - e_x * (b_x * kappa_x - atan(b_x * kappa_x))) + s_vx)
    }

    /// The lateral force of pure slip angle `alpha` at camber `gamma` under load `f_z`, N, and
    /// the friction coefficient `mu_y` it used.
    pub fn lateral(&self, alpha: f64, gamma: f64, f_z: f64) -> (f64, f64) {
        let sign = if gamma > 0.0 {
            1.0
        } else if gamma < 0.0 {
            -1.0
        } else {
            0.0
        };
        let s_hy = sign * (self.p_hy1 + self.p_hy3 * gamma.abs());
        let s_vy = sign * f_z * (self.p_vy1 + self.p_vy3 * gamma.abs());
        let alpha_y = alpha + s_hy;
        let mu_y = self.p_dy1 * (1.0 - self.p_dy3 * gamma * gamma);
        let c_y = self.p_cy1;
        let d_y = mu_y * f_z;
        let e_y = self.p_ey1;
        let k_y = f_z * self.p_ky1;
        let b_y = k_y / (c_y * d_y);
        let f_y = d_y
            * sin(c_y * atan(b_y * alpha_y - e_y * (b_y * alpha_y - atan(b_y * alpha_y))))
            + s_vy;
        (f_y, mu_y)
    }

    /// The longitudinal force under combined slip (`kappa`, `alpha`), from its pure-slip value
    /// `f0_x`, N.
    pub fn longitudinal_combined(&self, kappa: f64, alpha: f64, f0_x: f64) -> f64 {
        let s_hxalpha = self.r_hx1;
        let alpha_s = alpha + s_hxalpha;
        let b_xalpha = self.r_bx1 * cos(atan(self.r_bx2 * kappa));
        let c_xalpha = self.r_cx1;
        let e_xalpha = self.r_ex1;
        let d_xalpha = f0_x
            / cos(c_xalpha
                * atan(
                    b_xalpha * s_hxalpha
                        - e_xalpha * (b_xalpha * s_hxalpha - atan(b_xalpha * s_hxalpha)),
                ));
        d_xalpha
            * cos(c_xalpha
                * atan(
                    b_xalpha * alpha_s - e_xalpha * (b_xalpha * alpha_s - atan(b_xalpha * alpha_s)),
                ))
    }

    /// The lateral force under combined slip (`kappa`, `alpha`) at camber `gamma`, from its
    /// pure-slip value `f0_y` and friction `mu_y` under load `f_z`, N.
    #[allow(clippy::too_many_arguments)] // the formula's own arguments
    pub fn lateral_combined(
        &self,
        kappa: f64,
        alpha: f64,
        gamma: f64,
        mu_y: f64,
        f_z: f64,
        f0_y: f64,
    ) -> f64 {
        let s_hykappa = self.r_hy1;
        let kappa_s = kappa + s_hykappa;
        let b_ykappa = self.r_by1 * cos(atan(self.r_by2 * (alpha - self.r_by3)));
        let c_ykappa = self.r_cy1;
        let e_ykappa = self.r_ey1;
        let d_ykappa = f0_y
            / cos(c_ykappa
                * atan(
                    b_ykappa * s_hykappa
                        - e_ykappa * (b_ykappa * s_hykappa - atan(b_ykappa * s_hykappa)),
                ));
        let d_vykappa =
            mu_y * f_z * (self.r_vy1 + self.r_vy3 * gamma) * cos(atan(self.r_vy4 * alpha));
        let s_vykappa = d_vykappa * sin(self.r_vy5 * atan(self.r_vy6 * kappa));
        d_ykappa
            * cos(c_ykappa
                * atan(
                    b_ykappa * kappa_s - e_ykappa * (b_ykappa * kappa_s - atan(b_ykappa * kappa_s)),
                ))
            + s_vykappa
    }
}

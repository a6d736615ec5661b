//! Published field measurements of the saltation flux `Q(u*)` for sand of
//! about our default grain size, to put beside the model and the laws.
//!
//! Values of Table 1 of each paper, as transcribed in the analysis scripts of
//! Martin & Kok (2017, Sci. Adv. 3, e1602569), who compiled them for their
//! study of saltation heights (the `u*` of Greeley et al. are those Kok &
//! Renno 2008 used). `Q` in g/m/s there, kg/m/s here.

/// One published data set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurements {
    /// Short citation, e.g. for a plot legend.
    pub label: &'static str,
    /// Median grain diameter \[m\].
    pub diameter: f64,
    /// `(u* [m/s], Q [kg/m/s])`.
    pub points: &'static [(f64, f64)],
}

/// Namikas (2003), Sedimentology 50, 303: a beach in California, median
/// diameter 250 um, vertical trap arrays 0-33 cm.
pub const NAMIKAS_2003: Measurements = Measurements {
    label: "Namikas 2003 (field, D = 250 um)",
    diameter: 250e-6,
    points: &[
        (0.32, 0.35e-3),
        (0.27, 0.76e-3),
        (0.32, 2.73e-3),
        (0.30, 2.12e-3),
        (0.38, 5.61e-3),
        (0.37, 5.86e-3),
        (0.38, 5.57e-3),
        (0.47, 11.80e-3),
        (0.63, 29.11e-3),
    ],
};

/// Greeley, Blumberg & Williams (1996), Sedimentology 43, 41: Death Valley,
/// diameter 230 um (the runs with a published `Q`).
pub const GREELEY_1996: Measurements = Measurements {
    label: "Greeley et al. 1996 (field, D = 230 um)",
    diameter: 230e-6,
    points: &[
        (0.35, 16.1e-3),
        (0.31, 2.7e-3),
        (0.54, 19.0e-3),
        (0.49, 19.0e-3),
        (0.41, 10.4e-3),
        (0.42, 10.4e-3),
    ],
};

/// Every data set above.
pub const ALL: [Measurements; 2] = [NAMIKAS_2003, GREELEY_1996];

/// Bagnold's impact-threshold coefficient `A` \[-\] in
/// `u*_it = A sqrt((s - 1) g D)`: 0.08 in his wind tunnel, against 0.1 for
/// the fluid threshold (Bagnold 1941, The Physics of Blown Sand and Desert
/// Dunes, Methuen, ch. 7), i.e. 0.18 m/s for 250 um quartz in air; wind
/// tunnels since then find 0.18-0.21 m/s for sand of that size (the review
/// of Kok et al. 2012, Rep. Prog. Phys. 75, 106901, section 2.1.3).
pub const BAGNOLD_IMPACT_THRESHOLD_COEFFICIENT: f64 = 0.08;

/// The measured impact threshold `u*_it = A sqrt((s - 1) g D)` \[m/s\] of
/// [`BAGNOLD_IMPACT_THRESHOLD_COEFFICIENT`] for the grains and fluid of `p`:
/// the value the model's prediction is reported beside.
pub fn bagnold_impact_threshold(p: &aeolian_core::Physics) -> f64 {
    BAGNOLD_IMPACT_THRESHOLD_COEFFICIENT
        * ((p.density_ratio() - 1.0) * p.gravity * p.diameter).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 0.08 sqrt(2162.27 x 9.81 x 2.5e-4) = 0.08 x 2.3026 = 0.1842 m/s.
    #[test]
    fn bagnold_impact_threshold_of_the_default_sand() {
        let u = bagnold_impact_threshold(&aeolian_core::Physics::default());
        assert!((u - 0.1842).abs() < 1e-4, "{u}");
    }

    /// The transcriptions are physically sensible: fluxes of 0.1-50 g/m/s at
    /// u* of 0.25-0.65 m/s, and the Duran-Kok law fits Namikas's points with
    /// a threshold below the smallest u* of the set.
    #[test]
    fn data_are_sane_and_fit_the_duran_kok_law() {
        for m in ALL {
            for &(u, q) in m.points {
                assert!(
                    (0.25..0.65).contains(&u) && (1e-4..0.05).contains(&q),
                    "{}",
                    m.label
                );
            }
        }
        let pts: Vec<crate::lawfit::QPoint> = NAMIKAS_2003
            .points
            .iter()
            .map(|&(u, q)| crate::lawfit::QPoint {
                u_star: u,
                q,
                q_error: 0.1 * q,
            })
            .collect();
        let f = crate::lawfit::fit_duran_kok(&aeolian_core::Physics::default(), &pts).unwrap();
        assert!(f.u_star_t > 0.1 && f.u_star_t < 0.27, "{f:?}");
        assert!(f.c > 0.0, "{f:?}");
    }
}

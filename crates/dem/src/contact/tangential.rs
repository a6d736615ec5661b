//! Tangential contact force: Cundall & Strack's incremental spring with a
//! dashpot and a Coulomb limit, with the spring's history kept over the life
//! of the contact.

use nalgebra::SVector;

/// Update the stored tangential spring `xi` \[m\] of a contact and return the
/// tangential force \[N\] on grain `i`. Vectors have `K = 3` components (3D
/// runs) or `K = 2` (2D runs, in the x-z plane); the formulas are the same.
///
/// 1. Project the history onto the current tangent plane (the contact normal
///    `n` turns as the grains roll): `xi <- xi - (xi.n) n`. As in LAMMPS
///    `gran/hooke/history`, the length is not restored: the projection loses
///    only `O(theta^2)` of it per step for a normal turning by `theta` per
///    step, and it can only lower the stored energy, never raise it.
/// 2. Stretch it by the relative tangential displacement of the step:
///    `xi <- xi + v_t dt`, with `v_t` the relative tangential velocity of the
///    contact points of `i` with respect to `j`.
/// 3. Trial force `F_t = -k_t xi - gamma_t v_t`.
/// 4. Coulomb: if `|F_t| > mu F_n`, scale it to `mu F_n` and reset the spring
///    to what that sliding force implies, `xi = -(F_t + gamma_t v_t) / k_t`
///    (LAMMPS `gran/hooke/history`). When `F_t` is limited the dashpot part
///    is kept inside the limit, so sliding dissipates and never stores energy.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn tangential_force<const K: usize>(
    xi: &mut SVector<f64, K>,
    n: &SVector<f64, K>,
    vt: &SVector<f64, K>,
    dt: f64,
    kt: f64,
    gamma_t: f64,
    mu: f64,
    fn_mag: f64,
) -> SVector<f64, K> {
    // 1. keep the spring in the tangent plane.
    *xi -= n * xi.dot(n);
    // 2. stretch.
    *xi += vt * dt;
    // 3. trial force.
    let mut ft = -(*xi * kt) - vt * gamma_t;
    // 4. Coulomb limit.
    let fmax = mu * fn_mag;
    let f2 = ft.norm_squared();
    if f2 > fmax * fmax {
        coulomb_limit(&mut ft, xi, vt, f2, fmax, kt, gamma_t);
    }
    ft
}

/// Step 4 of [`tangential_force`], for a trial force `ft` with `|ft|^2 = f2`
/// above `fmax^2`: `ft` scaled to `fmax`, and the spring reset to
/// `xi = -(F_t + gamma_t v_t) / k_t` (zero without a spring). The SIMD
/// contact loops call it for their sliding lanes, so that those get the
/// scalar bits.
#[inline(always)]
pub fn coulomb_limit<const K: usize>(
    ft: &mut SVector<f64, K>,
    xi: &mut SVector<f64, K>,
    vt: &SVector<f64, K>,
    f2: f64,
    fmax: f64,
    kt: f64,
    gamma_t: f64,
) {
    if f2 > 0.0 {
        *ft *= fmax / f2.sqrt();
    }
    *xi = if kt > 0.0 {
        -(*ft + vt * gamma_t) / kt
    } else {
        SVector::zeros()
    };
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    #[test]
    fn coulomb_limit_holds_and_spring_is_consistent() {
        let n = Vector3::new(0.0, 0.0, 1.0);
        let mut xi = Vector3::zeros();
        let vt = Vector3::new(1.0, 0.0, 0.0);
        let f = tangential_force(&mut xi, &n, &vt, 1.0, 10.0, 0.0, 0.5, 1.0);
        assert!((f.norm() - 0.5).abs() < 1e-14);
        // spring reset so that -kt xi equals the limited force.
        assert!((-(xi * 10.0) - f).norm() < 1e-14);
        // sticking regime: linear spring.
        let mut xi = Vector3::zeros();
        let f = tangential_force(&mut xi, &n, &(vt * 1e-3), 1.0, 10.0, 0.0, 0.5, 1.0);
        assert!((f + Vector3::new(1e-2, 0.0, 0.0)).norm() < 1e-15);
    }

    #[test]
    fn history_is_projected_into_the_tangent_plane() {
        let mut xi = Vector3::new(1.0, 0.0, 0.0);
        let n = Vector3::new(1.0, 0.0, 1.0).normalize();
        tangential_force(&mut xi, &n, &Vector3::zeros(), 0.0, 1.0, 0.0, 10.0, 10.0);
        assert!(xi.dot(&n).abs() < 1e-15);
        // projection: |xi| = cos(45 deg), never longer than before
        let len = xi.norm();
        assert!((len - 0.5f64.sqrt()).abs() < 1e-12, "{len}");
    }
}

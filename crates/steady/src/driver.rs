//! The coupled fixed point of docs/model.md §3.
//!
//! **Unknowns.** The lift-off rate `R` \[grains m^-2 s^-1\], the distribution
//! of lift-off velocities (the *population*: `steady.samples` Monte Carlo
//! samples) and the wind `u(z)`.
//!
//! **Map.** Fly every sample in the wind ([`trajectory::fly_ensemble`]); the
//! hops' grain-borne stress `tau_g(z)` (downward minus upward flux of
//! horizontal grain momentum, proportional to `R`) defines the wind
//! `du/dz = sqrt((rho_f u*^2 - tau_g) / rho_f) / (kappa z)`
//! ([`trajectory::ModifiedWind`]); the impacts, splashed at the bed Shields
//! number `tau*_b = tau_f(0) / ((rho_p - rho_f) g D)`, give the replacement
//! capacity `Lambda = <P_reb + N_ej>` ([`crate::population::replacement`]) and
//! the next population (their rebounds and ejecta, resampled).
//!
//! **Steady state.** `Lambda = 1` (each impact replaces itself), the wind
//! reproduces itself (`tau_f + tau_g = rho_f u*^2` at every height; its
//! violation is the *momentum residual*
//! `max_z |tau_f(z) + tau_g(z) - rho_f u*^2| / (rho_f u*^2)`, with `tau_f` the
//! stress of the wind the grains flew in and `tau_g` the stress of those
//! grains), and the population reproduces its distribution.
//!
//! **Parametrisation.** Instead of `R`, the unknown is the fraction of the
//! stress the grains carry at the bed, `T = tau_g(0) / (rho_f u*^2)` in
//! `[0, 1)`. For a trial `T` the wind is built with `tau_g(0) = T rho_f u*^2`,
//! the population is flown at unit rate, and `R = T rho_f u*^2 / tau_g,1(0)`
//! is the rate at which its grains carry exactly that stress (`tau_g,1` is the
//! stress per unit rate). This pins the bed stress, so that the wind iteration
//! at fixed `T` only adjusts the *shape* of `tau_g(z)` and converges
//! steadily, whereas iterating the wind at fixed `R` oscillates (more grains
//! -> weaker wind -> less stress -> stronger wind). `Lambda(T)` decreases from
//! `Lambda_0 = Lambda(0)` (clean wind) as `T -> 1` (the near-bed wind and
//! `tau*_b` vanish), and `T` is bounded: a safe root-finding problem, except
//! that a fixed population carries bed stresses only up to its
//! *attainability edge* `T_max < 1` (above it no wind exists: the rate of the
//! wind iteration runs away), and may still have `Lambda > 1` there.
//!
//! **Algorithm.**
//! 1. *Clean stage.* `T = 0`: the log-law wind, splash at `tau*` of `u*`. The
//!    population (started from a generic distribution) is iterated
//!    `steady.clean_generations` times towards the branching process's
//!    stationary lift-off distribution; `Lambda_0` of its impacts is the
//!    replacement capacity at vanishing transport. If `Lambda_0 <= 1` no
//!    steady state with `Q > 0` exists (grains only weaken the near-bed wind,
//!    which lowers `Lambda`): "no sustained saltation", `Q = 0`.
//! 2. *Coupled stage*, `steady.generations` populations. For each, with the
//!    population held fixed, find `T` with `Lambda(T) = 1`
//!    ([`crate::search::find_stress_fraction`], a pure function of the probe
//!    `T -> Lambda(T) - 1` that `solve` builds from `wind_for`): a secant in
//!    `x = ln(1 - T)` (steps of at most [`MAX_SECANT_STEP`]) inside the
//!    bracket `[T_lo, T_hi]` known so far (`Lambda > 1` at `T_lo`, `< 1` or
//!    unattainable at `T_hi`), falling back to reducing `1 - T` fourfold (no
//!    upper end yet) or to geometric bisection of `1 - T`; from the second
//!    generation on, its first step is a Newton step with the previous
//!    generation's slope ([`crate::search::slope_of`]). At each trial
//!    `T` the wind is iterated, `tau_g <- (1 - omega) tau_g + omega tau_g,new`
//!    (`omega` starts at `steady.wind_relaxation` and is halved, down to
//!    [`MIN_WIND_RELAXATION`], whenever the momentum residual fails to
//!    decrease), until the momentum residual is
//!    below a tenth of the current `|Lambda - 1|` (inexact solves; a step in `T`
//!    is only taken on a residual whose sign the wind error should not flip), and
//!    to `steady.momentum_tolerance` once `|Lambda - 1| < steady.replacement_tolerance`.
//!    Intermediate generations use `steady.generation_tolerance` for both; the
//!    next population is the offspring of the solved state's impacts.
//!    Near the attainability edge a loose wind can misjudge the sign of
//!    `Lambda - 1` (by five times its residual on the wide table), so an
//!    unattainable trial, or a collapsed bracket, makes the search *verify*
//!    the lower end with the wind solved to `steady.momentum_tolerance`, and
//!    fall back to the previous lower end if it proves false. A verified
//!    lower end with `Lambda > 1` within 1 % of `1 - T` of the edge means the
//!    population has no root: an intermediate generation then goes on from
//!    that state (its offspring in the weakened wind are the next
//!    population; this is how the clean-stage population, bred in the
//!    log-law wind, reaches the saltation branch on the wide table at
//!    u* >= 0.45 m/s instead of ending NotConverged at `T ~ 0.996`), the
//!    final generation reports NotConverged. The search keeps the smallest
//!    root, the dynamically reachable one (a layer grows from `T = 0` until
//!    `Lambda` first falls to 1). Why, and the evidence: [`crate::search`].
//!    None of this is reached on the default config; its results are unchanged.
//! 3. *Stationarity check.* The offspring of the final state's impacts are
//!    flown once more in the final wind at the final `R`: if the population is
//!    stationary their replacement capacity `Lambda'` is 1 up to Monte Carlo
//!    noise. The population residual `Lambda' - 1` must be within
//!    `max(steady.population_tolerance, POPULATION_NOISE_FACTOR x se(Lambda'))`.
//!
//! The reported state is the final solve's: wind, trajectories, stresses,
//! `T` and `Lambda` are mutually consistent to the tolerances.
//!
//! **Errors and averages over generations.** From generation
//! [`SPREAD_BURN_IN`] on, each coupled generation is a fresh, independent
//! draw of the stationary state (its population is resampled from the
//! previous one's offspring with its own streams, and solved for its own
//! `T`). The standard error of one generation's `R` and `Q` is the larger of
//! the delta method ([`monte_carlo_errors`]) and the spread over these
//! generations ([`generation_errors`]). With `steady.average_generations` a
//! converged state reports `R`, `Q` and the concentration and mass-flux
//! profiles as the means over the generations from [`AVERAGE_BURN_IN`] on
//! (the final one included; at least [`AVERAGE_MIN_GENERATIONS`], else the
//! final state's), so `Q` is still the
//! height integral of the reported mass flux, with that error divided by the
//! square root of their number; those generations are then solved to the
//! final tolerances, so that every state averaged is as accurate a root of
//! its population as the final one (a solve to `steady.generation_tolerance`
//! leaves a solver error in `T` that averaging would not remove). The hop
//! statistics (impact speeds and angles, hop lengths, the
//! saltation/reptation split) are always the final ensemble's. Every
//! trajectory ensemble is recorded in the history. Determinism: trajectories
//! are deterministic, splash draws and resampling use fixed streams
//! ([`crate::population`]), and every parallel result is collected in a fixed
//! order, so the result is bit-identical for any thread count.

use std::time::Instant;

use aeolian_core::Physics;
use aeolian_core::rng;
use splash::SplashFunction;
use trajectory::{
    EnsembleSummary, Hop, LiftoffSample, LogLaw, ModifiedWind, Profiles, TrajectoryConfig,
    WindProfile,
};

use crate::config::SteadyConfig;
use crate::error::SteadyError;
use crate::output::{
    Iteration, Outcome, Stage, SteadyProfiles, SteadyState, apparent_roughness, flux_height,
};
use crate::population::{self, Impact, RESAMPLE_INDEX, STEADY_STREAM};
use crate::search::{self, Probe, Search, Tolerances};

/// Mean lift-off speed of the initial population, in units of `u*` (a
/// generic start the clean stage forgets: lift-off speeds of saltating grains
/// are of order `u*` to a few `u*`).
pub const INITIAL_LIFTOFF_SPEED_OVER_U_STAR: f64 = 2.0;
/// Mean lift-off angle of the initial population \[deg\].
pub const INITIAL_LIFTOFF_ANGLE_DEG: f64 = 45.0;
/// Half-width of the uniform lift-off angle distribution of the initial population \[deg\].
pub const INITIAL_LIFTOFF_HALF_WIDTH_DEG: f64 = 30.0;
/// Bounds of the first guess of the bed stress fraction,
/// `T_0 = 1 - Lambda_0^-2` clamped to this interval. The guess assumes impact
/// speeds scale with the near-bed wind, `~ sqrt(tau_f(0)) = sqrt(1 - T) u*`,
/// and the replacement capacity with the impact speed, so that
/// `Lambda ~ Lambda_0 sqrt(1 - T)`; it is only the start of the secant.
pub const INITIAL_STRESS_FRACTION: (f64, f64) = (0.05, 0.99);
/// Smallest under-relaxation of the wind iteration: `omega` starts at
/// `steady.wind_relaxation` in every wind solve and is halved, down to this,
/// whenever the momentum residual fails to decrease.
pub const MIN_WIND_RELAXATION: f64 = 1.0 / 16.0;
/// A wind solve whose lift-off rate runs away beyond this factor of its first
/// iterate declares the bed stress fraction unattainable (no population of
/// this shape carries it; the grains take ever less momentum from an ever
/// weaker wind).
pub const RUNAWAY_RATE_FACTOR: f64 = 100.0;
pub use crate::search::{MAX_SECANT_STEP, WIND_TOLERANCE_FRACTION};
/// The population residual is accepted up to this multiple of its Monte Carlo
/// standard error: `3 sqrt(2)`, three standard errors of the difference of two
/// independent population means.
pub const POPULATION_NOISE_FACTOR: f64 = 4.242_640_687_119_285;

pub use crate::config::{
    AVERAGE_BURN_IN, AVERAGE_MIN_GENERATIONS, SPREAD_BURN_IN, SPREAD_MIN_GENERATIONS,
};

/// Stage indices of the random streams.
const STAGE_CLEAN: u64 = 1;
const STAGE_COUPLED: u64 = 2;

/// Everything a steady-state computation needs.
#[derive(Clone, Copy)]
pub struct Problem<'a> {
    pub physics: &'a Physics,
    pub trajectory: &'a TrajectoryConfig,
    pub steady: &'a SteadyConfig,
    pub splash: &'a dyn SplashFunction,
    /// Master seed of the run.
    pub seed: u64,
}

/// One flight of a population in one wind, and what follows from it.
struct Evaluation {
    /// `T = tau_g(0) / (rho_f u*^2)` the wind was built with \[-\].
    fraction: f64,
    /// Lift-off rate `R` \[m^-2 s^-1\].
    rate: f64,
    /// The grain-borne stress the wind was built from \[Pa\], at the profile edges.
    wind_stress: Vec<f64>,
    /// The stress of the hops flown, `R tau_g,1` \[Pa\].
    new_stress: Vec<f64>,
    /// The population flown in that wind at unit lift-off rate (profiles and
    /// rates scale with `R`); without profiles where nothing reads them (the
    /// clean stage's generations before its last, the threshold's stages).
    unit: Flown,
    impacts: Vec<Impact>,
    replacement: f64,
    replacement_error: f64,
    momentum_residual: f64,
    bed_fluid_stress: f64,
    bed_shields: f64,
    splash_shields: f64,
}

/// The two winds the driver flies its populations in, as one concrete type
/// so that the trajectory code is compiled for them (a predictable branch per
/// evaluation of the wind instead of a virtual call).
enum Wind {
    /// The clean log law (no grain-borne stress).
    Log(LogLaw),
    /// The wind as the grains modify it.
    Modified(ModifiedWind),
}

impl WindProfile for Wind {
    #[inline]
    fn speed(&self, z: f64) -> f64 {
        match self {
            Wind::Log(w) => w.speed(z),
            Wind::Modified(w) => w.speed(z),
        }
    }

    fn friction_velocity(&self, z: f64) -> Option<f64> {
        match self {
            Wind::Log(w) => w.friction_velocity(z),
            Wind::Modified(w) => w.friction_velocity(z),
        }
    }

    fn kink_height(&self) -> Option<f64> {
        match self {
            Wind::Log(w) => w.kink_height(),
            Wind::Modified(w) => w.kink_height(),
        }
    }
}

/// The hops of one evaluation, their summary, and their profiles if flown
/// with them.
struct Flown {
    hops: Vec<Hop>,
    summary: EnsembleSummary,
    profiles: Option<Profiles>,
}

impl Flown {
    /// The profiles; every evaluation whose profiles are read was flown with
    /// them ([`Problem::evaluate`] with `profiles`).
    fn profiles(&self) -> &Profiles {
        self.profiles
            .as_ref()
            .expect("an evaluation whose profiles are read is flown with them")
    }
}

impl Evaluation {
    /// The concentration and mass-flux profiles at this evaluation's rate
    /// `R` (the unit profiles times `R`, per bin).
    fn scaled_profiles(&self) -> (Vec<f64>, Vec<f64>) {
        let r = self.rate;
        let scaled = |p: &[f64]| p.iter().map(|c| r * c).collect();
        (
            scaled(&self.unit.profiles().concentration),
            scaled(&self.unit.profiles().mass_flux),
        )
    }
}

/// A computation that stopped without meeting its tolerances.
struct Failure {
    last: Evaluation,
    reason: String,
}

/// Result of a wind solve at fixed bed stress fraction.
enum WindSolve {
    /// Converged: the evaluation and the next wind-iteration stress (the
    /// start of a further refinement).
    Converged(Evaluation, Vec<f64>),
    /// Ran out of iterations.
    Failed(Failure),
    /// No rate carries this bed stress.
    Unattainable,
}

/// Result of the search for the bed stress fraction of one population.
enum Solved {
    /// `Lambda = 1` within tolerance.
    Root(Evaluation),
    /// No root (the search's [`Search::NoRoot`]): the verified lower end, and why.
    NoRoot(Evaluation, String),
    /// Failed or out of wind solves.
    Failed(Failure),
}

/// Bookkeeping of one steady-state computation.
struct Run {
    history: Vec<Iteration>,
    discarded: usize,
    counts0: splash::ClampCounts,
    start: Instant,
    clean_replacement: f64,
    /// The solved state of each coupled generation from [`SPREAD_BURN_IN`] on.
    generations: Vec<GenerationState>,
}

/// What a converged report averages over the stationary generations.
struct GenerationState {
    /// Its index among the coupled generations.
    generation: usize,
    /// Lift-off rate `R` \[m^-2 s^-1\].
    rate: f64,
    /// Transport rate `Q` \[kg m^-1 s^-1\].
    transport_rate: f64,
    /// `R` x the unit concentration and mass-flux profiles (per bin), kept
    /// only for the generations `steady.average_generations` averages over.
    profiles: Option<(Vec<f64>, Vec<f64>)>,
}

/// The profiles of a generation the averages run over (kept for every
/// generation from [`AVERAGE_BURN_IN`] on when averaging).
fn averaged_profiles(g: &GenerationState) -> &(Vec<f64>, Vec<f64>) {
    g.profiles
        .as_ref()
        .expect("an averaged generation keeps its profiles")
}

/// Element-wise mean of equally long vectors (at least one).
fn mean_of<'v>(vs: impl ExactSizeIterator<Item = &'v [f64]>) -> Vec<f64> {
    let k = vs.len() as f64;
    let mut sum: Vec<f64> = Vec::new();
    for v in vs {
        if sum.is_empty() {
            sum = v.to_vec();
        } else {
            sum.iter_mut().zip(v).for_each(|(a, b)| *a += b);
        }
    }
    sum.into_iter().map(|a| a / k).collect()
}

impl Problem<'_> {
    /// Check every input.
    pub fn validate(&self) -> Result<(), SteadyError> {
        self.physics.validate()?;
        self.trajectory.validate()?;
        self.steady.validate()?;
        Ok(())
    }

    fn rho_u2(&self, u_star: f64) -> f64 {
        self.physics.fluid_density * u_star * u_star
    }

    fn edges(&self) -> Result<Vec<f64>, SteadyError> {
        Ok(self.trajectory.height_grid()?.edges().to_vec())
    }

    fn z0(&self) -> f64 {
        self.trajectory.roughness_length(self.physics.diameter)
    }

    /// The wind whose grain-borne stress is `stress` (the log law if it is zero).
    fn wind(&self, u_star: f64, stress: &[f64]) -> Result<Wind, SteadyError> {
        let p = self.physics;
        Ok(if stress.iter().all(|&t| t == 0.0) {
            Wind::Log(LogLaw::new(u_star, p.von_karman, self.z0())?)
        } else {
            Wind::Modified(ModifiedWind::new(
                u_star,
                p.von_karman,
                self.z0(),
                p.fluid_density,
                &self.edges()?,
                stress,
            )?)
        })
    }

    /// Fly `population` at unit rate in the wind built from `wind_stress`,
    /// whose bed value is `fraction rho_f u*^2`, at the rate that carries it:
    /// `R = fraction rho_f u*^2 / tau_g,1(0)` (or at `rate`, if given). `None`
    /// if the grains gain no horizontal momentum (`tau_g,1(0) <= 0`): no rate
    /// carries that stress. Without `profiles` (allowed only for the clean
    /// wind, `fraction = 0`, whose stress profile is zero at any rate) the
    /// hops are the same and the height profiles are not tallied.
    fn evaluate(
        &self,
        u_star: f64,
        fraction: f64,
        wind_stress: Vec<f64>,
        population: &[LiftoffSample],
        rate: Option<f64>,
        profiles: bool,
    ) -> Result<Option<Evaluation>, SteadyError> {
        let p = self.physics;
        let rho_u2 = self.rho_u2(u_star);
        let wind = self.wind(u_star, &wind_stress)?;
        let (t, w, s) = (self.trajectory, &wind, self.seed);
        let unit = if profiles {
            let e = trajectory::fly_ensemble(p, t, w, population, 1.0, s)?;
            Flown {
                hops: e.hops,
                summary: e.summary,
                profiles: Some(e.profiles),
            }
        } else {
            assert!(
                fraction == 0.0 && rate.is_none(),
                "only the clean stage is flown without profiles"
            );
            let (hops, summary) = trajectory::fly_ensemble_hops(p, t, w, population, 1.0, s)?;
            Flown {
                hops,
                summary,
                profiles: None,
            }
        };
        let unit_stress = match &unit.profiles {
            Some(pr) => pr.grain_stress(),
            // the clean wind at T = 0: the rate below is 0, so is the stress
            None => vec![0.0; wind_stress.len()],
        };
        let rate = match rate {
            Some(r) => r,
            None if fraction == 0.0 => 0.0,
            None if unit_stress[0] <= 0.0 => return Ok(None),
            None => fraction * rho_u2 / unit_stress[0],
        };
        let new_stress: Vec<f64> = unit_stress.iter().map(|t| rate * t).collect();
        let momentum_residual = wind_stress
            .iter()
            .zip(&new_stress)
            .map(|(old, new)| ((rho_u2 - old).max(0.0) + new - rho_u2).abs() / rho_u2)
            .fold(0.0, f64::max);
        let bed_fluid_stress = (rho_u2 - wind_stress[0]).max(0.0);
        let bed_shields = p.shields_of_stress(bed_fluid_stress);
        let splash_shields = self.steady.frozen_shields.unwrap_or(bed_shields);
        let impacts = population::impacts(&unit.hops, population);
        let (replacement, replacement_error) =
            population::replacement(self.splash, &impacts, splash_shields, p.speed_scale());
        Ok(Some(Evaluation {
            fraction,
            rate,
            wind_stress,
            new_stress,
            unit,
            impacts,
            replacement,
            replacement_error,
            momentum_residual,
            bed_fluid_stress,
            bed_shields,
            splash_shields,
        }))
    }

    fn record(&self, history: &mut Vec<Iteration>, stage: Stage, e: &Evaluation) {
        history.push(Iteration {
            stage,
            bed_stress_fraction: e.fraction,
            liftoff_rate: e.rate,
            replacement: e.replacement,
            momentum_residual: e.momentum_residual,
            bed_shields: e.bed_shields,
            transport_rate: e.rate * e.unit.summary.transport_rate,
            mean_impact_speed: e.unit.summary.impact_speed,
        });
    }

    /// The offspring of `e`'s impacts, resampled to `steady.samples`, and the
    /// number of drawn lift-offs that could not fly; `None` if no impact sent
    /// any grain off (the population died out).
    fn next_population(
        &self,
        e: &Evaluation,
        stage: u64,
        generation: u64,
    ) -> Option<(Vec<LiftoffSample>, usize)> {
        let off = population::offspring(
            self.splash,
            &e.impacts,
            e.splash_shields,
            self.physics.speed_scale(),
            self.seed,
            stage,
            generation,
        );
        if off.children.is_empty() {
            return None;
        }
        let mut r = rng::stream(
            self.seed,
            &[STEADY_STREAM, stage, generation, RESAMPLE_INDEX],
        );
        Some((
            population::resample(&off.children, self.steady.samples, &mut r),
            off.discarded,
        ))
    }

    /// Stage 1: the population in the clean log-law wind. Returns the last
    /// population, its evaluation (with its profiles if `profiles`: a steady
    /// state reads them, the threshold search does not; the generations
    /// before the last are flown without, as nothing reads theirs) and the
    /// discarded lift-offs.
    fn clean_stage(
        &self,
        u_star: f64,
        history: &mut Vec<Iteration>,
        profiles: bool,
    ) -> Result<(Vec<LiftoffSample>, Evaluation, usize), SteadyError> {
        let zeros = vec![0.0; self.edges()?.len()];
        let mut population = trajectory::sample_liftoffs(
            self.steady.samples,
            INITIAL_LIFTOFF_SPEED_OVER_U_STAR * u_star,
            INITIAL_LIFTOFF_ANGLE_DEG,
            INITIAL_LIFTOFF_HALF_WIDTH_DEG,
            self.seed,
        )?;
        let mut discarded = 0;
        let clean = |population: &[LiftoffSample], profiles: bool| {
            self.evaluate(u_star, 0.0, zeros.clone(), population, None, profiles)
                .map(|e| e.expect("T = 0 is attainable"))
        };
        for g in 0..self.steady.clean_generations {
            let last = g + 1 == self.steady.clean_generations;
            let e = clean(&population, profiles && last)?;
            self.record(history, Stage::Clean, &e);
            if last {
                return Ok((population, e, discarded));
            }
            match self.next_population(&e, STAGE_CLEAN, g as u64) {
                Some((p, d)) => {
                    population = p;
                    discarded += d;
                }
                // Extinct: no impact sends anything off; this generation's
                // Lambda says why (flown again with its profiles if they
                // are wanted: the same hops).
                None if profiles => {
                    return Ok((population.clone(), clean(&population, true)?, discarded));
                }
                None => return Ok((population, e, discarded)),
            }
        }
        unreachable!("clean_generations >= 1 is validated")
    }

    /// The replacement capacity at vanishing transport, `Lambda_0(u*)` (the
    /// clean stage): a steady state with `Q > 0` exists iff it exceeds 1.
    pub fn clean_replacement(&self, u_star: f64) -> Result<f64, SteadyError> {
        self.validate()?;
        Ok(self
            .clean_stage(u_star, &mut Vec::new(), false)?
            .1
            .replacement)
    }

    /// `Lambda_0(u*)` and its Monte Carlo standard error (the threshold's
    /// uncertainty, [`crate::threshold::impact_threshold`]).
    pub fn clean_replacement_with_error(&self, u_star: f64) -> Result<(f64, f64), SteadyError> {
        self.validate()?;
        let e = self.clean_stage(u_star, &mut Vec::new(), false)?.1;
        Ok((e.replacement, e.replacement_error))
    }

    /// The wind for a fixed population at bed stress fraction `fraction`,
    /// iterated from `guess` (rescaled to the bed value `fraction rho_f u*^2`)
    /// until the momentum residual is below `tol`. Unattainable: the grains
    /// gain no momentum (`tau_g,1(0) <= 0`), or the rate runs away (see
    /// [`RUNAWAY_RATE_FACTOR`]).
    #[allow(clippy::too_many_arguments)]
    fn wind_for(
        &self,
        u_star: f64,
        fraction: f64,
        guess: &[f64],
        population: &[LiftoffSample],
        tol: f64,
        generation: usize,
        history: &mut Vec<Iteration>,
    ) -> Result<WindSolve, SteadyError> {
        let mut omega = self.steady.wind_relaxation;
        let scale = if guess[0] > 0.0 {
            fraction * self.rho_u2(u_star) / guess[0]
        } else {
            0.0
        };
        let mut stress: Vec<f64> = guess.iter().map(|t| t * scale).collect();
        let mut previous_residual = f64::INFINITY;
        let mut first_rate: Option<f64> = None;
        for it in 0..self.steady.max_iterations {
            let Some(e) =
                self.evaluate(u_star, fraction, stress.clone(), population, None, true)?
            else {
                return Ok(WindSolve::Unattainable);
            };
            self.record(history, Stage::Coupled(generation), &e);
            let first_rate = *first_rate.get_or_insert(e.rate);
            if e.rate > RUNAWAY_RATE_FACTOR * first_rate {
                // More and more grains are needed to carry this stress, each
                // taking less momentum from an ever weaker wind: unattainable.
                return Ok(WindSolve::Unattainable);
            }
            if e.momentum_residual >= previous_residual {
                // The iteration overshoots (a narrow population responds sharply): damp it.
                omega = (omega * 0.5).max(MIN_WIND_RELAXATION);
            }
            previous_residual = e.momentum_residual;
            let next: Vec<f64> = e
                .wind_stress
                .iter()
                .zip(&e.new_stress)
                .map(|(o, n)| (1.0 - omega) * o + omega * n)
                .collect();
            if e.momentum_residual < tol {
                return Ok(WindSolve::Converged(e, next));
            }
            if it + 1 == self.steady.max_iterations {
                let reason = format!(
                    "generation {generation}: the wind at bed stress fraction T = {fraction:.6} did not converge: \
                     momentum residual {:.3e} after {} iterations (tolerance {tol:e}); lower steady.wind_relaxation \
                     or raise steady.max_iterations",
                    e.momentum_residual, self.steady.max_iterations
                );
                return Ok(WindSolve::Failed(Failure { last: e, reason }));
            }
            stress = next;
        }
        unreachable!("max_iterations >= 2 is validated")
    }

    /// Stage 2, one generation: the bed stress fraction `T` with
    /// `Lambda(T) = 1` for a fixed population (see the module docs and
    /// [`crate::search`]).
    #[allow(clippy::too_many_arguments)]
    fn solve(
        &self,
        u_star: f64,
        population: &[LiftoffSample],
        guess: f64,
        shape: &[f64],
        clean_replacement: f64,
        slope: Option<f64>,
        tol_replacement: f64,
        tol_momentum: f64,
        generation: usize,
        history: &mut Vec<Iteration>,
    ) -> Result<(Solved, Option<f64>), SteadyError> {
        let mut shape = shape.to_vec();
        // (T, Lambda - 1) of every converged probe: the next generation's slope hint
        let mut values: Vec<(f64, f64)> = Vec::new();
        let mut last: Option<Evaluation> = None;
        let mut failure: Option<Failure> = None;
        let tol = Tolerances {
            replacement: tol_replacement,
            momentum: tol_momentum,
            loose: self.steady.generation_tolerance,
            verify: self.steady.momentum_tolerance,
        };
        let probe = |t: f64, tol_wind: f64| -> Result<Probe, SteadyError> {
            Ok(
                match self.wind_for(u_star, t, &shape, population, tol_wind, generation, history)? {
                    WindSolve::Unattainable => Probe::Unattainable,
                    WindSolve::Failed(f) => {
                        failure = Some(f);
                        Probe::Failed
                    }
                    WindSolve::Converged(e, next) => {
                        if t > 0.0 {
                            // (the clean wind carries no grain stress: no shape)
                            shape = next;
                        }
                        values.push((t, e.replacement - 1.0));
                        let p = Probe::Value {
                            f: e.replacement - 1.0,
                            momentum: e.momentum_residual,
                        };
                        last = Some(e);
                        p
                    }
                },
            )
        };
        let search = search::find_stress_fraction(
            probe,
            guess,
            clean_replacement - 1.0,
            slope,
            tol,
            self.steady.max_iterations,
        )?;
        let slope = search::slope_of(&values).or(slope);
        let (lo, hi) = match search {
            Search::Found { .. } => {
                return Ok((Solved::Root(last.expect("a root was evaluated")), slope));
            }
            Search::Failed => {
                return Ok((
                    Solved::Failed(failure.expect("the failed wind solve")),
                    slope,
                ));
            }
            Search::NoRoot { lo, hi } => {
                let e = last.expect("the lower end was evaluated");
                let reason = format!(
                    "generation {generation}: the population has no bed stress fraction with Lambda = 1: \
                     Lambda = {:.4} > 1 with the converged wind at T = {lo:.6}, and no wind or Lambda < 1 at \
                     T = {hi:.6} (the largest stress it can carry, or a jump of Lambda across 1)",
                    e.replacement
                );
                return Ok((Solved::NoRoot(e, reason), slope));
            }
            Search::Subcritical { hi } => {
                let e = last.expect("T = 0 was evaluated");
                let reason = format!(
                    "generation {generation}: the population replaces itself only {:.4} +- {:.4} times per impact \
                     even in the clean wind (T = 0), and less than once at every T up to {hi:.6}: u* = {u_star} m/s \
                     is within the Monte Carlo noise of the impact threshold",
                    e.replacement, e.replacement_error
                );
                return Ok((Solved::NoRoot(e, reason), slope));
            }
            Search::NotConverged { lo, hi } => (lo, hi),
        };
        let e = last.ok_or_else(|| {
            SteadyError::Config(aeolian_core::ConfigError::new(
                "steady.max_iterations",
                self.steady.max_iterations,
                "enough iterations for one attainable bed stress",
            ))
        })?;
        let reason = format!(
            "generation {generation}: the bed stress fraction did not converge: replacement residual {:.3e} (tolerance \
             {tol_replacement:e}), momentum residual {:.3e} (tolerance {tol_momentum:e}), T bracketed in \
             [{lo:.6}, {hi:.6}] after {} wind solves; raise steady.max_iterations",
            e.replacement - 1.0,
            e.momentum_residual,
            self.steady.max_iterations
        );
        Ok((Solved::Failed(Failure { last: e, reason }), slope))
    }

    /// The steady state at friction velocity `u_star` \[m/s\].
    pub fn steady_state(&self, u_star: f64) -> Result<SteadyState, SteadyError> {
        self.validate()?;
        aeolian_core::validate::positive("u_star", u_star)?;
        let mut run = Run {
            history: Vec::new(),
            discarded: 0,
            counts0: self.splash.clamp_counts(),
            start: Instant::now(),
            clean_replacement: f64::NAN,
            generations: Vec::new(),
        };
        let (mut population, clean, discarded) =
            self.clean_stage(u_star, &mut run.history, true)?;
        run.discarded = discarded;
        run.clean_replacement = clean.replacement;
        let lambda0 = clean.replacement;
        if lambda0 <= 1.0 {
            return Ok(self.report(u_star, Outcome::NoSustainedSaltation, &clean, f64::NAN, run));
        }

        let (lo, hi) = INITIAL_STRESS_FRACTION;
        let mut fraction = (1.0 - lambda0.powi(-2)).clamp(lo, hi);
        let mut shape = clean.unit.profiles().grain_stress();
        // d(Lambda - 1)/d ln(1 - T) near the root, from the previous generation
        let mut slope: Option<f64> = None;
        let n = self.steady.generations;
        for g in 0..n {
            let final_generation = g + 1 == n;
            let averaged = self.steady.average_generations && g >= AVERAGE_BURN_IN;
            let (tr, tm) = if final_generation || averaged {
                (
                    self.steady.replacement_tolerance,
                    self.steady.momentum_tolerance,
                )
            } else {
                (
                    self.steady.generation_tolerance,
                    self.steady.generation_tolerance,
                )
            };
            let (solved, next_slope) = self.solve(
                u_star,
                &population,
                fraction,
                &shape,
                lambda0,
                slope,
                tr,
                tm,
                g,
                &mut run.history,
            )?;
            slope = next_slope;
            let e = match solved {
                Solved::Root(e) => {
                    if g >= SPREAD_BURN_IN {
                        run.generations.push(GenerationState {
                            generation: g,
                            rate: e.rate,
                            transport_rate: e.rate * e.unit.summary.transport_rate,
                            profiles: averaged.then(|| e.scaled_profiles()),
                        });
                    }
                    e
                }
                // An intermediate population without a root: its state at the
                // largest stress it can carry breeds the next one (module docs).
                Solved::NoRoot(e, _) if !final_generation => e,
                Solved::NoRoot(last, reason) | Solved::Failed(Failure { last, reason }) => {
                    return Ok(self.report(
                        u_star,
                        Outcome::NotConverged(reason),
                        &last,
                        f64::NAN,
                        run,
                    ));
                }
            };
            let Some((next, d)) = self.next_population(&e, STAGE_COUPLED, g as u64) else {
                let reason = format!(
                    "generation {g}: the impacts sent no grain off (the population died out)"
                );
                return Ok(self.report(u_star, Outcome::NotConverged(reason), &e, f64::NAN, run));
            };
            run.discarded += d;
            if final_generation {
                // Stationarity: the offspring, flown in the same wind at the same rate.
                let check = self
                    .evaluate(
                        u_star,
                        e.fraction,
                        e.wind_stress.clone(),
                        &next,
                        Some(e.rate),
                        true,
                    )?
                    .expect("a given rate is always attainable");
                self.record(&mut run.history, Stage::Check, &check);
                let residual = check.replacement - 1.0;
                let allowed = self
                    .steady
                    .population_tolerance
                    .max(POPULATION_NOISE_FACTOR * check.replacement_error);
                let outcome = if residual.abs() <= allowed {
                    Outcome::Converged
                } else {
                    Outcome::NotConverged(format!(
                        "the lift-off population is not stationary: the offspring of the final state replace \
                         themselves {:.4} times per impact in the same wind (allowed deviation from 1: {allowed:.4}, \
                         the larger of steady.population_tolerance and {POPULATION_NOISE_FACTOR:.2} x its Monte Carlo \
                         error {:.4}); raise steady.generations or steady.samples",
                        check.replacement, check.replacement_error
                    ))
                };
                return Ok(self.report(u_star, outcome, &e, residual, run));
            }
            population = next;
            if e.fraction > 0.0 {
                // (a subcritical generation's state is the clean wind: keep the last guess)
                fraction = e.fraction;
                shape = e.wind_stress;
            }
        }
        unreachable!("generations >= 2 is validated")
    }

    /// Assemble the report of the final evaluation `e`.
    fn report(
        &self,
        u_star: f64,
        outcome: Outcome,
        e: &Evaluation,
        population_residual: f64,
        run: Run,
    ) -> SteadyState {
        let p = self.physics;
        let rho_u2 = self.rho_u2(u_star);
        let unit = &e.unit;
        let edges = unit.profiles().edges.clone();
        let r = e.rate;
        let wind_profile = self
            .wind(u_star, &e.wind_stress)
            .expect("this wind was built before");
        let wind: Vec<f64> = edges.iter().map(|&z| wind_profile.speed(z)).collect();
        let fluid_stress: Vec<f64> = e
            .wind_stress
            .iter()
            .map(|t| (rho_u2 - t).max(0.0))
            .collect();
        let top = edges.len() - 1;
        let counts = self.splash.clamp_counts();
        let s = &unit.summary;
        let transport = r > 0.0;
        // With `steady.average_generations`, a converged state reports R, Q and
        // the concentration and mass-flux profiles as means over the stationary
        // generations (module docs, "Errors and averages over generations"); anything
        // else the final state's.
        let g: Vec<&GenerationState> = run
            .generations
            .iter()
            .filter(|x| x.generation >= AVERAGE_BURN_IN)
            .collect();
        let k = g.len();
        let averaged = self.steady.average_generations
            && transport
            && outcome == Outcome::Converged
            && k >= AVERAGE_MIN_GENERATIONS;
        let (rate, q, concentration, mass_flux) = if averaged {
            (
                g.iter().map(|x| x.rate).sum::<f64>() / k as f64,
                g.iter().map(|x| x.transport_rate).sum::<f64>() / k as f64,
                mean_of(g.iter().map(|x| averaged_profiles(x).0.as_slice())),
                mean_of(g.iter().map(|x| averaged_profiles(x).1.as_slice())),
            )
        } else {
            let (c, m) = e.scaled_profiles();
            (r, r * s.transport_rate, c, m)
        };
        let (rate_error, q_error) = if transport {
            // standard errors of one generation's R and Q, absolute
            let (r_mc, q_mc) = monte_carlo_errors(&unit.hops);
            let pairs: Vec<(f64, f64)> = run
                .generations
                .iter()
                .map(|x| (x.rate, x.transport_rate))
                .collect();
            let (r_gen, q_gen) = generation_errors(&pairs);
            let (sr, sq) = (
                (r_mc * r).max(r_gen),
                (q_mc * r * s.transport_rate).max(q_gen),
            );
            // of the mean of k independent generations
            let m = if averaged { (k as f64).sqrt() } else { 1.0 };
            (sr / m / rate, sq / m / q)
        } else {
            (f64::NAN, f64::NAN)
        };
        SteadyState {
            u_star,
            shields: p.shields(u_star),
            outcome,
            transport_rate: q,
            transport_rate_error: q_error,
            liftoff_rate: rate,
            liftoff_rate_error: rate_error,
            bed_stress_fraction: e.fraction,
            mean_impact_speed: s.impact_speed,
            mean_impact_angle_deg: s.impact_angle_deg,
            mean_hop_length: s.length,
            mean_hop_height: s.height,
            bed_fluid_stress: e.bed_fluid_stress,
            bed_shields: e.bed_shields,
            splash_shields: e.splash_shields,
            replacement: e.replacement,
            replacement_residual: e.replacement - 1.0,
            replacement_error: e.replacement_error,
            momentum_residual: e.momentum_residual,
            population_residual,
            clean_replacement: run.clean_replacement,
            flux_height: if transport {
                flux_height(&edges, &mass_flux)
            } else {
                None
            },
            apparent_roughness: apparent_roughness(edges[top], wind[top], u_star, p.von_karman),
            split: crate::diagnostics::split(&unit.hops, self.steady.reptation_height * p.diameter),
            flux_efold: if transport {
                crate::diagnostics::exponential_fit(
                    &edges,
                    &mass_flux,
                    (self.steady.efold_fit_min, self.steady.efold_fit_max),
                )
            } else {
                None
            },
            profiles: SteadyProfiles {
                edges,
                wind,
                fluid_stress,
                grain_stress: e.new_stress.clone(),
                concentration,
                mass_flux,
            },
            splash_queries: counts.queries.saturating_sub(run.counts0.queries),
            splash_clamped: counts.clamped.saturating_sub(run.counts0.clamped),
            splash_clamped_by_axis: {
                let (c, c0) = (counts, run.counts0);
                let d = |a: [u64; 2], b: [u64; 2]| {
                    [a[0].saturating_sub(b[0]), a[1].saturating_sub(b[1])]
                };
                [
                    d(c.speed, c0.speed),
                    d(c.angle, c0.angle),
                    d(c.shields, c0.shields),
                ]
            },
            discarded_liftoffs: run.discarded,
            hops: run.history.len() * self.steady.samples,
            history: run.history,
            seconds: run.start.elapsed().as_secs_f64(),
        }
    }
}

/// Relative Monte Carlo standard errors `(of R, of Q)` at a given bed stress
/// fraction, from `n` equally weighted hops: with `x_i = m dv_x,i` the
/// horizontal momentum a grain takes from the wind and `L_i` its hop length,
/// `R = T rho_f u*^2 / mean(x)` and `Q = T rho_f u*^2 m mean(L) / mean(x)`, so
/// (delta method) `se(R)/R = sd(x) / (sqrt(n) mean(x))` and
/// `(se(Q)/Q)^2 = [var(L)/mean(L)^2 + var(x)/mean(x)^2 - 2 cov(L, x)/(mean(L) mean(x))] / n`.
/// The uncertainty of `T` itself (through that of `Lambda`) is not included:
/// the reported error is the larger of this and [`generation_errors`].
pub fn monte_carlo_errors(hops: &[Hop]) -> (f64, f64) {
    let n = hops.len() as f64;
    let mx = hops.iter().map(|h| h.momentum_gain_x).sum::<f64>() / n;
    let ml = hops.iter().map(|h| h.length).sum::<f64>() / n;
    let (mut vx, mut vl, mut c) = (0.0, 0.0, 0.0);
    for h in hops {
        let (dx, dl) = (h.momentum_gain_x - mx, h.length - ml);
        vx += dx * dx;
        vl += dl * dl;
        c += dx * dl;
    }
    let d = (n - 1.0).max(1.0);
    let (vx, vl, c) = (vx / d, vl / d, c / d);
    let rate = (vx / n).sqrt() / mx.abs();
    let q = ((vl / (ml * ml) + vx / (mx * mx) - 2.0 * c / (ml * mx)).max(0.0) / n).sqrt();
    (rate, q)
}

/// Standard errors `(of R, of Q)` \[m^-2 s^-1, kg m^-1 s^-1\] from the spread
/// of the coupled generations' solved states (`generations`: `(R_g, Q_g)`
/// from [`SPREAD_BURN_IN`] on): the sample standard deviations `sd(R_g)` and
/// `sd(Q_g)`; `(0, 0)` with fewer than [`SPREAD_MIN_GENERATIONS`]
/// generations.
///
/// Each generation is a fresh draw of the stationary population (its lift-offs
/// are resampled from the previous generation's offspring with their own
/// random streams) solved for its own `T`, so the spread of `Q_g` is the
/// sampling error of one generation's `Q` with everything that makes it: the
/// hops' lengths and momentum gains at a given `T` ([`monte_carlo_errors`])
/// and the Monte Carlo error of the root `T` of `Lambda(T) = 1`, which the
/// delta method leaves out and which dominates near the impact threshold,
/// where `Lambda` hardly changes with `T` (default config, u* = 0.2 m/s:
/// spread over 48 seeds 0.20 g/m/s, delta method 0.065, generation spread
/// 0.19; successive generations uncorrelated, lag-1 autocorrelation -0.02).
/// The error of one generation is the larger of the two estimates; that of
/// a converged report, a mean over the generations, is it divided by the
/// square root of their number (module docs).
pub fn generation_errors(generations: &[(f64, f64)]) -> (f64, f64) {
    if generations.len() < SPREAD_MIN_GENERATIONS {
        return (0.0, 0.0);
    }
    let (_, var_r) = splash::mean_var(generations.iter().map(|g| g.0));
    let (_, var_q) = splash::mean_var(generations.iter().map(|g| g.1));
    (var_r.sqrt(), var_q.sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The generation spread is the sample standard deviation (by hand:
    /// Q = 1, 2, 3, 6 has mean 3 and variance (4 + 1 + 0 + 9) / 3 = 14/3),
    /// and absent below the minimum count.
    #[test]
    fn generation_errors_are_the_sample_spread() {
        let g = [(10.0, 1.0), (10.0, 2.0), (10.0, 3.0), (10.0, 6.0)];
        let (r, q) = generation_errors(&g);
        assert_eq!(r, 0.0);
        assert!((q - (14.0f64 / 3.0).sqrt()).abs() < 1e-15, "{q}");
        assert_eq!(generation_errors(&g[..2]), (0.0, 0.0));
    }

    #[test]
    fn monte_carlo_errors_of_identical_hops_vanish() {
        let h = Hop {
            liftoff_velocity: [1.0, 1.0],
            spin: 0.0,
            impact_velocity: [2.0, -1.0],
            impact_speed: 5f64.sqrt(),
            impact_angle_deg: 26.6,
            length: 0.1,
            height: 0.01,
            flight_time: 0.2,
            momentum_gain_x: 1e-8,
            drag_impulse: [1e-8, 0.0],
            steps: 1,
            rejected_steps: 0,
        };
        let (r, q) = monte_carlo_errors(&[h; 10]);
        assert!(r.abs() < 1e-12 && q.abs() < 1e-12, "{r} {q}");
        let mut g = h;
        g.momentum_gain_x = 3e-8;
        // x = {1, 3} e-8: mean 2e-8, sd sqrt(2) e-8, n = 2 -> se/mean = 1/2.
        let (r, _) = monte_carlo_errors(&[h, g]);
        assert!((r - 0.5).abs() < 1e-12, "{r}");
    }
}

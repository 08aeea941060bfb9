//! The action selection network (§7.3.3, Appendix II): a simplified Motor Map with one element
//! per stored pattern, holding the learned action `w`, the search amplitude `a_q` and the mean
//! reward increase `b_q`. Generic over the action space: a motor action (step, turn) for the
//! representation layer, a modulation on the N-simplex for SPARK (§7.6.2).

use rand::Rng;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};

/// An action space the network can learn in.
pub trait ActionSpace: Clone {
    /// The space's limits and exploration widths.
    type Config;
    /// A random action: the first action of a new pattern, and the replacement of a failed one.
    fn random<R: Rng + ?Sized>(cfg: &Self::Config, rng: &mut R) -> Self;
    /// The explored action (7.44): `self + a_q·λ`, λ zero-mean Gaussian, brought back into the
    /// space (clamped or projected).
    fn explore<R: Rng + ?Sized>(&self, a_q: f64, cfg: &Self::Config, rng: &mut R) -> Self;
    /// The weighted average (1−ρ)·self + ρ·executed (7.45, as the text describes it).
    fn blend(&self, executed: &Self, rho: f64) -> Self;
    /// The action brought back within the space's limits. A convex combination of two actions
    /// inside the limits is inside them in exact arithmetic, but rounding can put it one ulp
    /// past a limit (π/4·(1−ρ) + π/4·ρ > π/4); [`ActionElement::learn`] confines every blend so
    /// that a learned action stays within the limits a loaded brain is validated against.
    /// Identity for actions already inside. Default: the identity.
    fn confine(self, _cfg: &Self::Config) -> Self {
        self
    }
}

/// What happens to a pattern's action after an unsuccessful one (DRF ≤ 0).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
pub enum FailurePolicy {
    /// Replace it by a random action (the chapter's "the action is replaced by a random one").
    #[default]
    #[value(name = "replace")]
    ReplaceRandom,
    /// Keep the weights.
    Keep,
}

/// Learning constants of the action network (Appendix II).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ActionParams {
    /// Initial search amplitude a_q of a new pattern. Default 1.
    pub a_init: f64,
    /// η_a of (7.42): how fast a_q shrinks at each emergence. Default 0.05.
    pub eta_a: f64,
    /// a_∞ of (7.42): the amplitude a_q converges to (0 stops exploring). Default 0.
    pub a_inf: f64,
    /// ρ of (7.41): rate of the mean reward increase b_q. Default 0.1.
    pub rho_b: f64,
    /// After DRF ≤ 0. Default [`FailurePolicy::ReplaceRandom`].
    pub failure: FailurePolicy,
}

impl Default for ActionParams {
    fn default() -> Self {
        Self {
            a_init: 1.0,
            eta_a: 0.05,
            a_inf: 0.0,
            rho_b: 0.1,
            failure: FailurePolicy::ReplaceRandom,
        }
    }
}

/// The largest search amplitude a_q (and a_init, a_∞) a brain may hold: the explored action
/// `w + a_q·λ` must stay where double precision resolves the simplex's unit sum (a modulation
/// explored by a_q = 1.8e19 projected to weights summing to 2). The default a_init is 1.
pub const AMPLITUDE_LIMIT: f64 = 1e3;

/// One element q of the action network.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ActionElement<A> {
    /// The learned action w_q.
    pub w: A,
    /// Search amplitude a_q.
    pub a_q: f64,
    /// Mean reward increase b_q.
    pub b_q: f64,
}

impl<A: ActionSpace> ActionElement<A> {
    /// A new element with a random action.
    pub fn new<R: Rng + ?Sized>(p: &ActionParams, cfg: &A::Config, rng: &mut R) -> Self {
        Self {
            w: A::random(cfg, rng),
            a_q: p.a_init,
            b_q: 0.0,
        }
    }

    /// The pattern emerged: a_q ← a_q + η_a·(a_∞ − a_q) (7.42 without neighbourhood), kept
    /// at most [`AMPLITUDE_LIMIT`] (a step toward a_∞ ≤ the limit can round one ulp past it;
    /// the cap changes nothing else).
    pub fn emerged(&mut self, p: &ActionParams) {
        self.a_q = (self.a_q + p.eta_a * (p.a_inf - self.a_q)).min(AMPLITUDE_LIMIT);
    }

    /// The action to execute: explored (7.44) while learning, the learned one otherwise.
    pub fn propose<R: Rng + ?Sized>(&self, explore: bool, cfg: &A::Config, rng: &mut R) -> A {
        if explore {
            self.w.explore(self.a_q, cfg, rng)
        } else {
            self.w.clone()
        }
    }

    /// Learn from the reward change `drf` that `executed` brought (Appendix II):
    /// DRF ≤ 0 → the failure policy; DRF > b_q → w ← (1−ρ)·w + ρ·A with ρ = min(DRF − b_q, 1)
    /// (7.45, 7.46), confined to the space's limits ([`ActionSpace::confine`]: changes only a
    /// blend rounded past a limit); then b_q ← b_q + ρ_b·(DRF − b_q) (7.41).
    pub fn learn<R: Rng + ?Sized>(
        &mut self,
        executed: &A,
        drf: f64,
        p: &ActionParams,
        cfg: &A::Config,
        rng: &mut R,
    ) {
        if drf <= 0.0 {
            if p.failure == FailurePolicy::ReplaceRandom {
                self.w = A::random(cfg, rng);
            }
        } else if drf > self.b_q {
            let rho = (drf - self.b_q).min(1.0);
            self.w = self.w.blend(executed, rho).confine(cfg);
        }
        self.b_q += p.rho_b * (drf - self.b_q);
    }
}

/// The representation layer's action (§7.3.3): a translational step (module, as a fraction of
/// the robot's largest step) and a rotation (phase).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MotorAction {
    /// Step as a fraction of the largest step, in [0, 1].
    pub module: f64,
    /// Rotation in radians, in [−max_turn_rad, max_turn_rad].
    pub phase_rad: f64,
}

/// Limits and exploration of [`MotorAction`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MotorConfig {
    /// Largest rotation per action, radians. Default π/4.
    pub max_turn_rad: f64,
    /// Standard deviation of λ1 (module), 0.2 (7.44).
    pub sigma_module: f64,
    /// Standard deviation of λ2 (phase), 1 rad (7.44).
    pub sigma_phase: f64,
}

impl Default for MotorConfig {
    fn default() -> Self {
        Self {
            max_turn_rad: std::f64::consts::FRAC_PI_4,
            sigma_module: 0.2,
            sigma_phase: 1.0,
        }
    }
}

impl ActionSpace for MotorAction {
    type Config = MotorConfig;
    fn random<R: Rng + ?Sized>(cfg: &MotorConfig, rng: &mut R) -> Self {
        Self {
            module: rng.random_range(0.0..=1.0),
            phase_rad: rng.random_range(-cfg.max_turn_rad..=cfg.max_turn_rad),
        }
    }
    fn explore<R: Rng + ?Sized>(&self, a_q: f64, cfg: &MotorConfig, rng: &mut R) -> Self {
        let l1 = gaussian(rng, cfg.sigma_module);
        let l2 = gaussian(rng, cfg.sigma_phase);
        Self {
            module: (self.module + a_q * l1).clamp(0.0, 1.0),
            phase_rad: (self.phase_rad + a_q * l2).clamp(-cfg.max_turn_rad, cfg.max_turn_rad),
        }
    }
    fn blend(&self, executed: &Self, rho: f64) -> Self {
        Self {
            module: (1.0 - rho) * self.module + rho * executed.module,
            phase_rad: (1.0 - rho) * self.phase_rad + rho * executed.phase_rad,
        }
    }
    /// Module in [0, 1], phase in [−max_turn_rad, max_turn_rad], as [`Self::explore`] clamps.
    fn confine(self, cfg: &MotorConfig) -> Self {
        Self {
            module: self.module.clamp(0.0, 1.0),
            phase_rad: self.phase_rad.clamp(-cfg.max_turn_rad, cfg.max_turn_rad),
        }
    }
}

/// A point of the (N−1)-simplex: N ≥ 1 weights ≥ 0 summing to 1, one per basic behaviour of a
/// SPARK set; for the chapter's set (k_o, k_a, k_p) (7.15). Written as a list of weights; it
/// also reads the tuple `(k_o, k_a, k_p)` of brain files written when the modulation had
/// three weights.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Simplex(pub Vec<f64>);

impl<'de> Deserialize<'de> for Simplex {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Weights;
        impl<'de> serde::de::Visitor<'de> for Weights {
            type Value = Vec<f64>;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a list of weights")
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> Result<Vec<f64>, A::Error> {
                let mut out = Vec::new();
                while let Some(v) = seq.next_element::<f64>()? {
                    out.push(v);
                }
                Ok(out)
            }
        }
        struct Point;
        impl<'de> serde::de::Visitor<'de> for Point {
            type Value = Simplex;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a simplex point (a list of weights)")
            }
            fn visit_newtype_struct<D: serde::Deserializer<'de>>(
                self,
                d: D,
            ) -> Result<Simplex, D::Error> {
                d.deserialize_any(Weights).map(Simplex)
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(self, seq: A) -> Result<Simplex, A::Error> {
                Weights.visit_seq(seq).map(Simplex)
            }
        }
        d.deserialize_newtype_struct("Simplex", Point)
    }
}

impl Simplex {
    /// The centre, every weight 1/N (N ≥ 1).
    pub fn centre(n: usize) -> Self {
        let n = n.max(1);
        Self(vec![1.0 / n as f64; n])
    }

    /// N, the number of weights.
    pub fn dim(&self) -> usize {
        self.0.len()
    }

    /// A point of `n` weights drawn uniformly on the simplex (a flat Dirichlet): `n` draws in
    /// order, whatever `n`.
    pub fn uniform<R: Rng + ?Sized>(n: usize, rng: &mut R) -> Self {
        let mut e = vec![0.0; n.max(1)];
        for v in &mut e {
            // −ln U with U in (0, 1]: exponential; normalised exponentials are uniform.
            *v = -(1.0 - rng.random::<f64>()).ln();
        }
        let s: f64 = e.iter().sum();
        if s > 0.0 {
            Self(e.into_iter().map(|v| v / s).collect())
        } else {
            Self::centre(n)
        }
    }
}

/// Exploration width of a [`Simplex`] modulation: the standard deviation of each λ component.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SimplexConfig {
    /// Default 0.2.
    pub sigma: f64,
}

impl Default for SimplexConfig {
    fn default() -> Self {
        Self { sigma: 0.2 }
    }
}

/// The action space of [`Simplex`]: its dimension N (the set's behaviours) and exploration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimplexSpace {
    /// N, the number of weights (≥ 1).
    pub dim: usize,
    /// The exploration width.
    pub exploration: SimplexConfig,
}

impl ActionSpace for Simplex {
    type Config = SimplexSpace;
    fn random<R: Rng + ?Sized>(cfg: &SimplexSpace, rng: &mut R) -> Self {
        Self::uniform(cfg.dim, rng)
    }
    fn explore<R: Rng + ?Sized>(&self, a_q: f64, cfg: &SimplexSpace, rng: &mut R) -> Self {
        let mut k = self.0.clone();
        for v in &mut k {
            *v += a_q * gaussian(rng, cfg.exploration.sigma);
        }
        project_to_simplex(&mut k);
        Self(k)
    }
    fn blend(&self, executed: &Self, rho: f64) -> Self {
        Self(
            self.0
                .iter()
                .zip(&executed.0)
                .map(|(w, e)| (1.0 - rho) * w + rho * e)
                .collect(),
        )
    }
    /// Each weight in [0, 1] (a blend of weights ≤ 1 can round to 1 + 1 ulp).
    fn confine(self, _cfg: &SimplexSpace) -> Self {
        Self(self.0.into_iter().map(|v| v.clamp(0.0, 1.0)).collect())
    }
}

fn gaussian<R: Rng + ?Sized>(rng: &mut R, sigma: f64) -> f64 {
    match Normal::new(0.0, sigma) {
        Ok(n) => n.sample(rng),
        Err(_) => 0.0,
    }
}

/// Euclidean projection onto the probability simplex {k ≥ 0, Σk = 1} (sort-based, exact).
pub fn project_to_simplex(k: &mut [f64]) {
    if k.is_empty() {
        return;
    }
    if k.iter().any(|v| !v.is_finite()) {
        let n = k.len() as f64;
        k.iter_mut().for_each(|v| *v = 1.0 / n);
        return;
    }
    let mut u: Vec<f64> = k.to_vec();
    u.sort_by(|a, b| b.total_cmp(a));
    let mut cumulative = 0.0;
    let mut theta = 0.0;
    for (j, &uj) in u.iter().enumerate() {
        cumulative += uj;
        let t = (cumulative - 1.0) / (j as f64 + 1.0);
        if uj - t > 0.0 {
            theta = t;
        }
    }
    k.iter_mut().for_each(|v| *v = (*v - theta).max(0.0));
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn learning_follows_7_45_and_7_46() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let p = ActionParams::default();
        let cfg = MotorConfig::default();
        let mut e = ActionElement {
            w: MotorAction {
                module: 0.5,
                phase_rad: 0.0,
            },
            a_q: 1.0,
            b_q: 0.1,
        };
        let executed = MotorAction {
            module: 0.9,
            phase_rad: 0.4,
        };
        // DRF − b_q = 0.3 < 1: ρ = 0.3, weighted average.
        e.learn(&executed, 0.4, &p, &cfg, &mut rng);
        assert!((e.w.module - (0.7 * 0.5 + 0.3 * 0.9)).abs() < 1e-12);
        assert!((e.w.phase_rad - 0.3 * 0.4).abs() < 1e-12);
        assert!((e.b_q - (0.1 + 0.1 * (0.4 - 0.1))).abs() < 1e-12);
        // DRF − b_q ≥ 1: ρ saturates at 1, w becomes the executed action.
        e.learn(&executed, 5.0, &p, &cfg, &mut rng);
        assert_eq!(e.w, executed);
        // 0 < DRF ≤ b_q: confirmed, not learned.
        let before = e.w;
        let b = e.b_q;
        e.learn(
            &MotorAction {
                module: 0.0,
                phase_rad: 0.0,
            },
            b * 0.5,
            &p,
            &cfg,
            &mut rng,
        );
        assert_eq!(e.w, before);
        // DRF ≤ 0: replaced by a random action, or kept.
        e.learn(&executed, -1.0, &p, &cfg, &mut rng);
        assert_ne!(e.w, before);
        let keep = ActionParams {
            failure: FailurePolicy::Keep,
            ..p
        };
        let w = e.w;
        e.learn(&executed, -1.0, &keep, &cfg, &mut rng);
        assert_eq!(e.w, w);
    }

    /// A value in [lo, hi], often exactly at an end (explored and random actions sit there).
    fn edgy(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
        match rng.random_range(0..4) {
            0 => lo,
            1 => hi,
            _ => rng.random_range(lo..=hi),
        }
    }

    /// A reward change: half the time just above b_q (ρ = DRF − b_q from 1e-18 to 1, where
    /// (1−ρ)·w + ρ·w rounds past w), else anything in [−2, 3].
    fn learning_drf(rng: &mut ChaCha8Rng, b_q: f64) -> f64 {
        if rng.random_bool(0.5) {
            b_q + 10f64.powf(rng.random_range(-18.0..=0.0))
        } else {
            rng.random_range(-2.0..=3.0)
        }
    }

    #[test]
    fn learning_keeps_motor_actions_within_their_limits() {
        // The invariant a loaded brain is validated against: whatever the update's inputs, the
        // learned module stays in [0, 1] and the phase within ±max_turn_rad. Without the
        // confine, w = e = −π/4 and ρ = 1e-16 round to −π/4 − 1 ulp.
        let mut rng = ChaCha8Rng::seed_from_u64(25);
        for max_turn in [std::f64::consts::FRAC_PI_4, 0.3, 1.0, std::f64::consts::PI] {
            let cfg = MotorConfig {
                max_turn_rad: max_turn,
                ..MotorConfig::default()
            };
            let p = ActionParams::default();
            for _ in 0..50_000 {
                let mut e = ActionElement {
                    w: MotorAction {
                        module: edgy(&mut rng, 0.0, 1.0),
                        phase_rad: edgy(&mut rng, -max_turn, max_turn),
                    },
                    a_q: rng.random_range(0.0..=1.0),
                    b_q: rng.random_range(-1.0..=1.0),
                };
                let executed = MotorAction {
                    module: edgy(&mut rng, 0.0, 1.0),
                    phase_rad: edgy(&mut rng, -max_turn, max_turn),
                };
                let drf = learning_drf(&mut rng, e.b_q);
                e.learn(&executed, drf, &p, &cfg, &mut rng);
                assert!(
                    (0.0..=1.0).contains(&e.w.module)
                        && (-max_turn..=max_turn).contains(&e.w.phase_rad),
                    "{:?} left the limits (max_turn {max_turn}, drf {drf})",
                    e.w
                );
            }
        }
    }

    #[test]
    fn learning_keeps_modulations_within_0_and_1() {
        let mut rng = ChaCha8Rng::seed_from_u64(26);
        let cfg = SimplexSpace {
            dim: 3,
            exploration: SimplexConfig::default(),
        };
        let p = ActionParams::default();
        for _ in 0..50_000 {
            let vertex = |rng: &mut ChaCha8Rng| {
                if rng.random_bool(0.5) {
                    let mut k = vec![0.0; 3];
                    k[rng.random_range(0..3)] = 1.0;
                    Simplex(k)
                } else {
                    Simplex::uniform(3, rng)
                }
            };
            let mut e = ActionElement {
                w: vertex(&mut rng),
                a_q: 1.0,
                b_q: rng.random_range(-1.0..=1.0),
            };
            let executed = vertex(&mut rng);
            let drf = learning_drf(&mut rng, e.b_q);
            e.learn(&executed, drf, &p, &cfg, &mut rng);
            assert!(e.w.0.iter().all(|v| (0.0..=1.0).contains(v)), "{:?}", e.w);
            assert!((e.w.0.iter().sum::<f64>() - 1.0).abs() < 1e-9, "{:?}", e.w);
        }
    }

    #[test]
    fn search_amplitude_shrinks_toward_a_inf() {
        let p = ActionParams {
            a_inf: 0.1,
            ..Default::default()
        };
        let mut e = ActionElement {
            w: Simplex::centre(3),
            a_q: 1.0,
            b_q: 0.0,
        };
        for _ in 0..1000 {
            e.emerged(&p);
        }
        assert!((e.a_q - 0.1).abs() < 1e-9);
    }

    #[test]
    fn simplex_points_stay_on_the_simplex() {
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let cfg = SimplexSpace {
            dim: 3,
            exploration: SimplexConfig::default(),
        };
        let mut mean = [0.0; 3];
        for _ in 0..3000 {
            let k = Simplex::uniform(3, &mut rng);
            let e = k.explore(1.0, &cfg, &mut rng);
            let b = k.blend(&e, 0.3);
            for s in [k.clone(), e, b] {
                assert!(s.0.iter().all(|&v| v >= 0.0));
                assert!((s.0.iter().sum::<f64>() - 1.0).abs() < 1e-9);
            }
            for (m, v) in mean.iter_mut().zip(&k.0) {
                *m += v / 3000.0;
            }
        }
        // Uniform on the simplex: each mean ≈ 1/3.
        assert!(
            mean.iter().all(|m| (m - 1.0 / 3.0).abs() < 0.02),
            "{mean:?}"
        );
    }

    #[test]
    fn projection_is_the_nearest_simplex_point() {
        let mut k = [0.5, 0.5, 0.5];
        project_to_simplex(&mut k);
        assert!(k.iter().all(|v| (v - 1.0 / 3.0).abs() < 1e-12));
        let mut k = [2.0, 0.0, -1.0];
        project_to_simplex(&mut k);
        assert_eq!(k, [1.0, 0.0, 0.0]);
        let mut k = [0.2, 0.3, 0.5];
        project_to_simplex(&mut k);
        assert!((k[0] - 0.2).abs() < 1e-12 && (k[2] - 0.5).abs() < 1e-12);
        let mut k = [f64::NAN, 0.0, 1.0];
        project_to_simplex(&mut k);
        assert!((k.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    }
}

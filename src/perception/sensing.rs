//! Sensing neurons (§7.3.1, §7.3.4): a staircase activation of ten learned levels over the
//! input range [−1, 1], shaped without supervision by (7.9)–(7.11).

use rand::Rng;
use serde::{Deserialize, Serialize};

/// Number of steps of a sensing neuron's activation (§7.3.4).
pub const SENSING_LEVELS: usize = 10;

/// The largest |θ| of a level: [`SensingNeuron::learn`] keeps every level within it, and a
/// loaded brain's levels must be (they become the RD-CNN's initial states, which must stay far
/// from single precision's overflow). Learned levels reach ±100 at most (docs/table-7-2.md),
/// so the bound changes no learned number.
pub const LEVEL_LIMIT: f64 = 1e6;

/// The largest h a brain may hold: the random step U[−h, h] needs a finite width (h = 1e308
/// made it infinite and the draw panicked). Learning only shrinks h (it starts at 0.5).
pub const H_LIMIT: f64 = 1e3;

/// One sensing neuron: output = the level θ_i of the input's bin. All levels start at 0
/// (Fig. 7.10); the random search amplitude h starts at 0.5 and ages by 0.999 (7.11).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SensingNeuron {
    /// θ1..θ10, non-decreasing.
    pub levels: [f64; SENSING_LEVELS],
    /// Half-width of the uniform random step, h of (7.11).
    pub h: f64,
}

impl Default for SensingNeuron {
    fn default() -> Self {
        Self {
            levels: [0.0; SENSING_LEVELS],
            h: 0.5,
        }
    }
}

impl SensingNeuron {
    /// The aging coefficient of (7.11).
    pub const AGING: f64 = 0.999;

    /// The bin (0-based) of `input`: bin i covers [−1 + 0.2·i, −1 + 0.2·(i+1)); inputs outside
    /// [−1, 1] fall in the first or last bin. Input 0.3 is in bin 6 (θ7 of the chapter).
    pub fn bin(input: f64) -> usize {
        let b = ((input + 1.0) / 0.2).floor();
        if b.is_nan() || b < 0.0 {
            0
        } else {
            (b as usize).min(SENSING_LEVELS - 1)
        }
    }

    /// The neuron's output for `input`.
    pub fn output(&self, input: f64) -> f64 {
        self.levels[Self::bin(input)]
    }

    /// One learning step after an unsuccessful action (DRF < 0), (7.9)–(7.11): rnd ~ U[−h, h];
    /// rnd > 0 raises θ_j for j ≥ i, rnd < 0 lowers θ_j for j ≤ i, so the staircase stays
    /// non-decreasing; then h ← 0.999·h. A level is kept within ±[`LEVEL_LIMIT`] (a monotone
    /// clamp, so the staircase stays sorted; learning never gets near it).
    pub fn learn<R: Rng + ?Sized>(&mut self, input: f64, rng: &mut R) {
        let i = Self::bin(input);
        // A brain holds h ≤ H_LIMIT (validated); the min only keeps U[−h, h] finite for a
        // neuron built by hand.
        let rnd = if self.h > 0.0 {
            let h = self.h.min(H_LIMIT);
            rng.random_range(-h..=h)
        } else {
            0.0
        };
        if rnd > 0.0 {
            self.levels[i..]
                .iter_mut()
                .for_each(|t| *t = (*t + rnd).min(LEVEL_LIMIT));
        } else if rnd < 0.0 {
            self.levels[..=i]
                .iter_mut()
                .for_each(|t| *t = (*t - -rnd).max(-LEVEL_LIMIT));
        }
        self.h *= Self::AGING;
    }

    /// [`Self::learn`], then every level clamped to [−bound, bound] when a bound is given
    /// (the clamp is monotone, so the staircase stays non-decreasing).
    pub fn learn_within<R: Rng + ?Sized>(&mut self, input: f64, bound: Option<f64>, rng: &mut R) {
        self.learn(input, rng);
        if let Some(b) = bound {
            let b = b.abs();
            self.levels.iter_mut().for_each(|t| *t = t.clamp(-b, b));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn bins_follow_the_chapter() {
        assert_eq!(SensingNeuron::bin(-1.0), 0);
        assert_eq!(SensingNeuron::bin(0.3), 6);
        assert_eq!(SensingNeuron::bin(0.999), 9);
        assert_eq!(SensingNeuron::bin(1.0), 9);
        assert_eq!(SensingNeuron::bin(-7.0), 0);
        assert_eq!(SensingNeuron::bin(f64::NAN), 0);
    }

    #[test]
    fn the_staircase_stays_non_decreasing_and_h_ages() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let mut sn = SensingNeuron::default();
        for k in 0..5000 {
            let input = rng.random_range(-1.0..=1.0);
            sn.learn(input, &mut rng);
            assert!(
                sn.levels.windows(2).all(|w| w[0] <= w[1]),
                "step {k}: {:?}",
                sn.levels
            );
        }
        assert!((sn.h - 0.5 * 0.999f64.powi(5000)).abs() < 1e-12);
        assert!(sn.levels.iter().any(|&l| l != 0.0));
    }

    #[test]
    fn a_positive_draw_raises_from_the_inputs_bin_upward() {
        // Fig. 7.11a: input 0.3 (θ7), rnd > 0 → θ7..θ10 rise by rnd, θ1..θ6 stay.
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        loop {
            let mut sn = SensingNeuron::default();
            sn.learn(0.3, &mut rng);
            let lv = sn.levels;
            if lv[9] > 0.0 {
                assert!(lv[..6].iter().all(|&l| l == 0.0));
                assert!(lv[6..].iter().all(|&l| l == lv[9]));
                break;
            }
            if lv[0] < 0.0 {
                // Fig. 7.11b: θ1..θ7 fall by |rnd|.
                assert!(lv[..7].iter().all(|&l| l == lv[0]));
                assert!(lv[7..].iter().all(|&l| l == 0.0));
            }
        }
    }

    #[test]
    fn bounded_levels_stay_within_the_bound_and_non_decreasing() {
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let mut sn = SensingNeuron::default();
        for _ in 0..5000 {
            // Inputs mostly in the top bin, as an obstacle sensor in open space.
            let input = if rng.random_bool(0.9) {
                1.0
            } else {
                rng.random_range(-1.0..=1.0)
            };
            sn.learn_within(input, Some(3.0), &mut rng);
            assert!(
                sn.levels.iter().all(|l| (-3.0..=3.0).contains(l)),
                "{:?}",
                sn.levels
            );
            assert!(sn.levels.windows(2).all(|w| w[0] <= w[1]));
        }
        let mut unbounded = SensingNeuron::default();
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let mut again = SensingNeuron::default();
        let mut rng2 = ChaCha8Rng::seed_from_u64(2);
        for _ in 0..100 {
            let input = rng.random_range(-1.0..=1.0);
            let _ = rng2.random_range(-1.0..=1.0);
            unbounded.learn(input, &mut rng);
            again.learn_within(input, None, &mut rng2);
        }
        assert_eq!(unbounded, again, "no bound is the unbounded rule");
    }
}

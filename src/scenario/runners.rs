//! Each runner's character: drawn from the scenario's per-field
//! distributions with the scenario seed, then overridden where the scenario
//! names a value for that box.

use super::{Distribution, RunnerCharacter, Scenario};
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use rand_distr::{Distribution as _, Normal};

/// Stream id of the character draws; other random uses of the seed take
/// other streams, so adding one never changes the runners drawn.
pub const CHARACTER_STREAM: u64 = 1;

/// Draws from `d`: a normal variate, redrawn until it falls in
/// `[min, max]` (clamped after 64 tries, which only a mean far outside the
/// bounds could need, and validation forbids that).
fn draw(d: &Distribution, rng: &mut ChaCha8Rng) -> f64 {
    if d.sd == 0.0 {
        return d.mean.clamp(d.min, d.max);
    }
    let normal = Normal::new(d.mean, d.sd).expect("validated: sd is finite and >= 0");
    for _ in 0..64 {
        let v = normal.sample(rng);
        if (d.min..=d.max).contains(&v) {
            return v;
        }
    }
    d.mean.clamp(d.min, d.max)
}

/// The characters of all runners, in box order. Each box has its own random
/// stream (seed, stream = `CHARACTER_STREAM` = 1, word position by box), so a
/// runner's draw does not depend on how many runners come before it.
pub fn resolve_runners(s: &Scenario) -> Vec<RunnerCharacter> {
    let r = &s.runners;
    (1..=r.count)
        .map(|box_number| {
            let mut rng = ChaCha8Rng::seed_from_u64(s.simulation.seed);
            rng.set_stream(CHARACTER_STREAM);
            rng.set_word_pos(box_number as u128 * 1024);
            // The fields in the table's order, then the style: the order
            // is part of the seed contract (`runner_fields`).
            let mut c = RunnerCharacter::drawn(box_number, r, &mut rng, draw, |rng| {
                r.styles.pick(rand::RngExt::random::<f64>(rng))
            });
            if let Some(o) = r.overrides.iter().find(|o| o.box_number == box_number) {
                c.override_with(o);
            }
            c
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{DEFAULT_SCENARIO_TOML, RunnerOverride, parse_str};

    fn default() -> Scenario {
        parse_str(DEFAULT_SCENARIO_TOML, "default").unwrap()
    }

    #[test]
    fn draws_are_deterministic_and_in_bounds() {
        let s = default();
        let a = resolve_runners(&s);
        assert_eq!(a, resolve_runners(&s));
        assert_eq!(a.len(), 8);
        for c in &a {
            assert!((18.9..=20.1).contains(&c.top_speed), "{c:?}");
            assert!((0.05..=0.30).contains(&c.reaction_time), "{c:?}");
            assert_eq!(c.body_radius, 0.35);
        }
        // Runners differ from each other (sd > 0).
        assert!(a.windows(2).all(|w| w[0].top_speed != w[1].top_speed));
    }

    #[test]
    fn a_box_draw_does_not_depend_on_the_field_size() {
        let mut s = default();
        let eight = resolve_runners(&s);
        s.runners.count = 3;
        let three = resolve_runners(&s);
        assert_eq!(&eight[..3], &three[..]);
    }

    #[test]
    fn seed_changes_draws_and_overrides_win() {
        let mut s = default();
        let before = resolve_runners(&s);
        s.simulation.seed += 1;
        assert_ne!(before, resolve_runners(&s));
        s.runners.overrides.push(RunnerOverride {
            box_number: 2,
            top_speed: Some(20.0),
            name: Some("Fast Freddie".into()),
            ..Default::default()
        });
        let c = &resolve_runners(&s)[1];
        assert_eq!((c.top_speed, c.name.as_str()), (20.0, "Fast Freddie"));
    }
}

//! Each runner's character: drawn from the scenario's per-field
//! distributions with the scenario seed, then overridden where the scenario
//! names a value for that box.

use super::grading::{
    Dog, GRADING_STREAM, MAX_CANDIDATES_PER_RUNNER, RatingModel, band, on_the_day, rating, style_ground,
};
use super::{Distribution, ModelSpec, RunnerCharacter, RunningStyle, Scenario};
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
    if r.grading.enabled {
        return graded_runners(s);
    }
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

/// The model constants a rating of `s`'s dogs reads.
fn rating_model(s: &Scenario) -> RatingModel {
    RatingModel {
        distance: s.race.distance,
        grip: s.model.grip,
        drive: s.model.drive,
        fatigue_rate: s.model.fatigue_rate,
        fatigue_onset: s.model.fatigue_onset,
    }
}

/// What a rating reads of a character, with `model`'s line offsets.
fn dog(c: &RunnerCharacter, model: &ModelSpec) -> Dog {
    let offset = match c.style {
        RunningStyle::Railer => 0.0,
        RunningStyle::Middle => model.style_middle_offset,
        RunningStyle::Wide => model.style_wide_offset,
    };
    Dog {
        reaction_time: c.reaction_time,
        stride_acceleration: c.stride_acceleration,
        top_speed: c.top_speed,
        extra_ground: style_ground(offset, model.style_bend_draw),
        stamina: c.stamina,
    }
}

/// The characters of a graded field (`scenario::grading`), in box order,
/// each with its form on the day: candidates drawn from one stream (seed,
/// stream [`GRADING_STREAM`]), each in the table's order, then its style,
/// then its `starts` past runs' form draws and its form on the day.
fn graded_runners(s: &Scenario) -> Vec<RunnerCharacter> {
    let r = &s.runners;
    let g = &r.grading;
    let m = rating_model(s);
    let mut rng = ChaCha8Rng::seed_from_u64(s.simulation.seed);
    rng.set_stream(GRADING_STREAM);
    let standard = Normal::new(0.0, 1.0).expect("a standard normal");
    let mut field: Vec<(RunnerCharacter, f64)> = Vec::with_capacity(r.count);
    let mut rest: Vec<(RunnerCharacter, f64, f64)> = Vec::new();
    let mut grade = None;
    for _ in 0..r.count * MAX_CANDIDATES_PER_RUNNER {
        if field.len() == r.count {
            break;
        }
        let mut c = RunnerCharacter::drawn(0, r, &mut rng, draw, |rng| {
            r.styles.pick(rand::RngExt::random::<f64>(rng))
        });
        let past: Vec<f64> = (0..g.starts).map(|_| standard.sample(&mut rng)).collect();
        let today = standard.sample(&mut rng);
        let bounds = (r.top_speed.min, r.top_speed.max);
        let rated = rating(&dog(&c, &s.model), &past, g, bounds, &m);
        c.top_speed = on_the_day(c.top_speed, today, g.form_sd, bounds);
        let b = band(rated, g.band_width);
        if *grade.get_or_insert(b) == b {
            field.push((c, rated));
        } else {
            rest.push((c, rated, rated));
        }
    }
    // Places still empty: the closest-rated of the rest (ties by draw order).
    if field.len() < r.count
        && let Some(centre) = grade.map(|b| (b as f64 + 0.5) * g.band_width)
    {
        for x in &mut rest {
            x.2 = (x.1 - centre).abs();
        }
        rest.sort_by(|a, b| a.2.total_cmp(&b.2));
        let missing = r.count - field.len();
        field.extend(rest.into_iter().take(missing).map(|(c, rated, _)| (c, rated)));
    }
    field
        .into_iter()
        .enumerate()
        .map(|(i, (mut c, _))| {
            c.box_number = i + 1;
            c.name = format!("Box {}", i + 1);
            if let Some(o) = r.overrides.iter().find(|o| o.box_number == c.box_number) {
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
    fn a_graded_field_is_closer_in_ability_than_an_ungraded_one() {
        let mut s = default();
        let m = rating_model(&s);
        // The spread (fastest to slowest) of the field's expected times, s.
        let spread = |f: &[RunnerCharacter]| {
            let t: Vec<f64> = f
                .iter()
                .map(|c| super::super::grading::expected_time(&dog(c, &s.model), c.top_speed, &m))
                .collect();
            t.iter().copied().fold(f64::MIN, f64::max) - t.iter().copied().fold(f64::MAX, f64::min)
        };
        let (mut graded, mut ungraded) = (0.0, 0.0);
        for seed in 1..=50 {
            s.simulation.seed = seed;
            s.runners.grading.enabled = false;
            ungraded += spread(&resolve_runners(&s)) / 50.0;
            s.runners.grading.enabled = true;
            let f = resolve_runners(&s);
            assert_eq!(f, resolve_runners(&s), "seed {seed}: the same field twice");
            assert_eq!(
                f.iter().map(|c| c.box_number).collect::<Vec<_>>(),
                (1..=8).collect::<Vec<_>>()
            );
            assert!(f.iter().all(|c| (18.9..=20.4).contains(&c.top_speed)), "{f:?}");
            graded += spread(&f) / 50.0;
        }
        // Ungraded: about 1.4 s between the field's fastest and slowest
        // expected times; graded within a 0.25 s band, plus the form on the
        // day (0.5 % of top speed, ~0.13 s): under half of that.
        assert!(ungraded > 1.0, "{ungraded}");
        assert!(graded < 0.5 * ungraded, "graded {graded} s vs ungraded {ungraded} s");
    }

    #[test]
    fn a_rating_counts_the_ground_a_style_runs() {
        let s = default();
        let m = rating_model(&s);
        let mut c = resolve_runners(&s)[0].clone();
        let time = |c: &RunnerCharacter| super::super::grading::expected_time(&dog(c, &s.model), c.top_speed, &m);
        c.style = RunningStyle::Railer;
        let railer = time(&c);
        c.style = RunningStyle::Wide;
        // 2.4 m × (1 − 0.35) × 2π = 9.80 m more at its top speed (~0.5 s),
        // and a little more tiredness over the longer run (at most a fifth
        // more: 0.12 m/s² over ~23 s past its onset).
        let wide = time(&c) - railer;
        let ground = 2.4 * 0.65 * std::f64::consts::TAU / c.top_speed;
        assert!(
            ground <= wide && wide <= 1.2 * ground && (0.45..0.7).contains(&wide),
            "{wide} vs {ground}"
        );
        // The middle line, half as far out: about half of that.
        c.style = RunningStyle::Middle;
        let middle = time(&c) - railer;
        assert!(0.5 * ground <= middle && middle <= 0.6 * wide, "{middle} vs {wide}");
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

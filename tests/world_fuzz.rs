//! Whatever a user types, loading a world never panics, every problem points inside the file,
//! and a world that loads simulates without panics or NaN. `fuzz/` (docs/reliability.md, "Fuzzing")
//! runs the same checks under libFuzzer for millions of inputs; this is its stable-Rust share.

use proptest::prelude::*;
use proxemic::world::{World, line_column, render_report};

fn shipped() -> Vec<String> {
    proxemic::world::world_files("worlds")
        .unwrap()
        .iter()
        .map(|f| std::fs::read_to_string(f).unwrap())
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]
    #[test]
    fn mutated_worlds_load_or_fail_cleanly(
        which in 0usize..64,
        start_frac in 0.0f64..1.0,
        len in 0usize..12,
        insert in "[ -~\n]{0,12}",
    ) {
        let texts = shipped();
        let text = &texts[which % texts.len()];
        let mut start = (start_frac * text.len() as f64) as usize;
        while !text.is_char_boundary(start) { start -= 1; }
        let mut end = (start + len).min(text.len());
        while !text.is_char_boundary(end) { end -= 1; }
        let mutated = format!("{}{}{}", &text[..start], insert, &text[end..]);
        let loaded = World::from_source("fuzz.toml", &mutated);
        if let Ok(world) = &loaded {
            // A world that validates must also simulate without panics or NaN.
            let mut sim = proxemic::sim::Sim::new(world.clone());
            let mut runner = proxemic::runner::Runner::new(&mut sim);
            for _ in 0..50 {
                runner.step(&mut []).unwrap();
            }
            for i in 0..sim.robot_count() {
                let s = sim.robot_state_of(i);
                prop_assert!(s.pose.x_m.is_finite() && s.pose.y_m.is_finite() && s.v_mps.is_finite());
            }
        }
        if let Err(e) = loaded {
            let lines = mutated.lines().count().max(1);
            for p in e.problems() {
                prop_assert!(p.line >= 1 && p.line <= lines + 1, "{p:?}");
                prop_assert!(p.span.start <= p.span.end && p.span.end <= mutated.len(), "{p:?}");
                prop_assert!(
                    mutated.is_char_boundary(p.span.start) && mutated.is_char_boundary(p.span.end),
                    "{p:?}"
                );
                // The place printed is the span's own (the fuzz target checks the same).
                prop_assert_eq!((p.line, p.column), line_column(&mutated, p.span.start), "{:?}", p);
                prop_assert!(!p.message.is_empty());
            }
            prop_assert!(!e.problems().is_empty());
            let first = &e.problems()[0];
            let place = format!("fuzz.toml:{}:{}", first.line, first.column);
            prop_assert!(e.to_string().contains(&place), "{}", e);
            prop_assert!(!render_report(&e).is_empty());
        }
    }
}

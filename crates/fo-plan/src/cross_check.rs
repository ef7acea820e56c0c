//! Cross-checks of the strategies against each other (tests only): the exact levels of
//! backward induction against the sensorless arc search and the AND/OR search.

#[cfg(test)]
mod tests {
    use crate::levels::tests::{model, rough_disc, subsets};
    use crate::levels::{LEVEL_BUDGET, Levels};
    use crate::search::{Search, Value};
    use crate::sensor::SensorModel;
    use crate::sensorless::{ArcCache, sensorless_plan};

    /// With nothing read, the levels' values are the lengths of the shortest sensorless
    /// sequences, which the arc-bounded search finds by a different route (collapsing gap
    /// arcs), with every overlap range an action and with minimum margins.
    #[test]
    fn sensorless_values_match_the_arc_search() {
        for (seed, margin_deg) in (0..3).flat_map(|s| [(s, 0.0), (s, 0.4), (s, 1.5)]) {
            let p = model(&rough_disc(13 + 3 * seed, 0.03, seed), SensorModel::None)
                .with_min_margin_rad(f64::to_radians(margin_deg))
                .expect("a margin");
            let n = p.n();
            let levels = Levels::build(&p, &[p.all_states()], 64, LEVEL_BUDGET)
                .expect("levels of a small part");
            for set in subsets(n, 60).chain([p.all_states()]) {
                let arcs = sensorless_plan(&p, &ArcCache::default(), set, 4 * n)
                    .ok()
                    .map(|s| s.len() as u16);
                assert_eq!(
                    levels.value(set),
                    arcs,
                    "n = {n}, ±{margin_deg}°, set {set}"
                );
            }
        }
    }

    /// With widths read, the levels' values are those of the AND/OR search on its own
    /// (which `tests/optimality.rs` checks against a plain reference).
    #[test]
    fn diameter_values_match_the_search() {
        for (seed, margin_deg) in [(0, 0.0), (1, 0.0), (2, 0.0), (0, 0.5), (1, 1.0)] {
            let sensor = SensorModel::Diameter { delta_m: 0.0004 };
            let p = model(&rough_disc(17 + seed, 0.03, seed), sensor)
                .with_min_margin_rad(f64::to_radians(margin_deg))
                .expect("a margin");
            let n = p.n();
            let levels = Levels::build(&p, &[p.all_states()], 64, LEVEL_BUDGET)
                .expect("levels of a small part");
            assert!(
                p.single_channel_cliques().is_some_and(|c| c.len() > 1),
                "the widths should separate some states"
            );
            // Levels stopped after G_1 answer only the search's shallow questions.
            let cut = Levels::build(&p, &[p.all_states()], 1, LEVEL_BUDGET).expect("levels");
            let mut search = Search::new(&p);
            let mut helped = Search::with_levels(&p, cut);
            let mut exact = Search::with_levels(&p, levels.clone());
            let cap = 4 * n as u16;
            for set in subsets(n, 40).chain([p.all_states()]) {
                let searched = search.value(set, cap);
                let as_option = match searched {
                    Value::Optimal(v) => Some(v),
                    Value::NoPlan => None,
                    Value::BudgetSpent { .. } => panic!("an unlimited search ran out"),
                };
                assert_eq!(
                    levels.value(set),
                    as_option,
                    "n = {n}, ±{margin_deg}°, set {set}"
                );
                assert_eq!(helped.value(set, cap), searched, "n = {n}, set {set}");
                assert_eq!(exact.value(set, cap), searched, "n = {n}, set {set}");
                assert_eq!(levels.solves(set, 0), Some(p.is_goal(set)));
            }
            // Complete levels leave nothing to search, not even the small-set tables.
            assert_eq!(exact.meter().expansions(), 0);
            assert!(search.meter().expansions() > 0);
        }
    }
}

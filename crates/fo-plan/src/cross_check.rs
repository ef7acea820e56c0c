//! Cross-checks of the strategies against each other (tests only): the exact levels of
//! backward induction against the sensorless arc search and the AND/OR search, and levels
//! grown in a second round against the search that answers beyond the first round's.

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

    /// The many-state polygons of `tests/common` at the tolerances where their plans are
    /// longest (7 pushes after the first on the 24-gons): the values of the first push's
    /// branches with the levels grown deeper (as the optimal strategy grows them) are those
    /// of the search with the first round's levels alone, which searches every question
    /// beyond them (the search of before the second round; `tests/diameter.rs` checks both
    /// against an exhaustive reference where that finishes).
    #[test]
    fn grown_levels_give_the_values_the_search_finds() {
        use crate::greedy::no_plan_cap;
        use crate::levels::DEEP_LEVEL_BUDGET;
        use crate::model::Model;
        use crate::set::StateSet;
        // (The 40-gon's first level is already too large for a second round to go deeper.)
        for (name, delta_mm, deeper) in [
            ("irregular-24a", 0.3, true),
            ("irregular-24b", 0.5, true),
            ("irregular-40a", 0.5, false),
        ] {
            let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("tests/common")
                .join(format!("{name}.toml"));
            // ok: a test of the shipped fixtures, which parse.
            let part = fo_geom::Part::from_path(&path).expect("a fixture");
            let sensor = SensorModel::Diameter {
                delta_m: delta_mm * 1e-3,
            };
            let p = Model::new(&fo_geom::Mechanics::new(&part), sensor).expect("a model");
            let mut first = Vec::new();
            p.first_push_outcomes(&mut first);
            let roots: Vec<StateSet> = first.iter().map(|o| o.states).collect();
            let cap = no_plan_cap(&p);
            let shallow = Levels::build(&p, &roots, cap, LEVEL_BUDGET).expect("levels");
            let mut deep = shallow.clone();
            deep.grow(&p, &roots, cap, DEEP_LEVEL_BUDGET);
            let (mut searched, mut grown) = (
                Search::with_levels(&p, shallow.clone()),
                Search::with_levels(&p, deep.clone()),
            );
            let mut longest = 0;
            for &r in &roots {
                let v = searched.value(r, cap);
                assert_eq!(grown.value(r, cap), v, "{name} ±{delta_mm} mm, root {r}");
                let Value::Optimal(v) = v else {
                    panic!("{name}: {v:?}");
                };
                longest = longest.max(v);
            }
            assert!(longest >= 5, "{name} ±{delta_mm} mm: {longest}");
            // Where the second round went deeper, it left the search less to do.
            assert!(
                !shallow.decide_within(&roots, cap),
                "{name}: the first round decided"
            );
            let (g, s) = (grown.meter().expansions(), searched.meter().expansions());
            assert!(if deeper { g < s } else { g == s }, "{name}: {g}, {s}");
        }
    }
}

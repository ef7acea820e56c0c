//! scratch
use fo_geom::Part;
use fo_plan::{Algorithm, Planner, SensorModel, StateSet};
fn main() {
    let path = std::env::args().nth(1).unwrap();
    let part = Part::from_path(std::path::Path::new(&path)).unwrap();
    let p = Planner::new(&part, SensorModel::None).unwrap();
    let n = p.n();
    let l = |s: StateSet| p.plan_from(s, Algorithm::Optimal).unwrap().length;
    println!("all: {}", l(p.all_states()));
    let mut best2 = 0;
    let mut best3 = (0, 0, 0, 0);
    for a in 0..n {
        for b in a + 1..n {
            best2 = best2.max(l(StateSet::from_ids([a, b])));
            for c in b + 1..n {
                let v = l(StateSet::from_ids([a, b, c]));
                if v > best3.0 {
                    best3 = (v, a, b, c);
                }
            }
        }
    }
    println!("max pair {best2}, max triple {best3:?}");
    let mut best4 = 0;
    for a in 0..n {
        for b in a + 1..n {
            for c in b + 1..n {
                for d in c + 1..n {
                    if (a + b + c + d) % 3 != 0 {
                        continue;
                    }
                    best4 = best4.max(l(StateSet::from_ids([a, b, c, d])));
                }
            }
        }
    }
    println!("max quad (sampled) {best4}");
}

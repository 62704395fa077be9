//! What real elements cost a single run: car-nl against the same car with a 7-point
//! PCHIP damper table and bump and rebound stops, and against that strut with friction
//! too, over a sine road that reaches the stops, with RK4 and DOPRI5.
//!
//! The runs take turns, one run each, thousands of times, so that all see the same
//! load on a shared machine; the figures are the fastest run, the 10th percentile and
//! the median of each, and their ratios to car-nl, the figures to quote (with the CPU
//! model).
//! `cargo bench -p qcar --bench struts`; results are in docs/elements.md.

use qcar::scenario::Scenario;
use std::hint::black_box;
use std::time::Instant;

const ROAD: &str = "[road]\ntype = \"sine\"\namplitude = 0.05\nomega = 20.0\n";
const STRUT: &str = "[vehicle.damper]
points = [[-2.0, -1800.0], [-0.5, -900.0], [-0.1, -320.0], [0.0, 0.0], [0.1, 600.0], [0.4, 1500.0], [2.0, 3600.0]]
[vehicle.bump_stop]
gap = 0.02
points = [[0.0, 0.0], [0.01, 600.0], [0.02, 2000.0], [0.03, 6000.0]]
[vehicle.rebound_stop]
gap = 0.03
k1 = 1e5
";
const FRICTION: &str = "[vehicle.friction]\nforce = 40.0\n";

fn main() {
    // `cargo bench` passes `--bench`; a name given after `--` picks one method.
    let only: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with("--"))
        .collect();
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|c| {
            c.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|m| m.trim().to_string())
        })
        .unwrap_or_else(|| "unknown".into());
    println!("cpu: {cpu}");
    for (method, solver, rounds) in [
        ("rk4", "", 4000),
        ("dopri5", "[solver]\nmethod = \"dopri5\"\n", 800),
    ] {
        if !only.is_empty() && !only.iter().any(|o| method.contains(o.as_str())) {
            continue;
        }
        let strut_friction = format!("{STRUT}{FRICTION}");
        let setups = ["", STRUT, strut_friction.as_str()].map(|elements| {
            let text = format!("[vehicle]\npreset = \"car-nl\"\n{elements}{ROAD}{solver}");
            Scenario::from_toml(&text, "bench")
                .and_then(|s| s.to_setup())
                .expect("valid benchmark scenario")
        });
        let mut times = [Vec::new(), Vec::new(), Vec::new()];
        for _ in 0..rounds {
            for (setup, t) in setups.iter().zip(&mut times) {
                let start = Instant::now();
                black_box(setup.run_states().expect("runs"));
                t.push(start.elapsed().as_secs_f64() * 1e6);
            }
        }
        for t in &mut times {
            t.sort_by(f64::total_cmp);
        }
        let at = |t: &[f64], q: f64| t[(q * (t.len() - 1) as f64) as usize];
        for (label, q) in [("fastest", 0.0), ("10th percentile", 0.1), ("median", 0.5)] {
            let [a, b, c] = [&times[0], &times[1], &times[2]].map(|t| at(t, q));
            println!(
                "{method:6} {label:15}  car-nl {a:7.1} us  with the strut {b:7.1} us  ratio {:.3}  \
                 and friction {c:7.1} us  ratio {:.3}",
                b / a,
                c / a
            );
        }
    }
}

//! A first tour of the library: the study's car over its sine road, with both solvers,
//! checked against the exact solution of the linear model.
//!
//! Run with `cargo run -p qcar --example quickstart`.

use qcar::linear;
use qcar::model::preset;
use qcar::scenario::{MethodKind, Scenario};
use qcar::Signal;

fn main() -> Result<(), qcar::Error> {
    // A scenario is plain data; every field has a documented default (the study's car,
    // linear, on A = 0.15 m, w = 30 rad/s, RK4 at 0.005 s for 5 s).
    let mut scenario = Scenario::default();
    let rk4 = scenario.to_simulation()?.run()?;

    scenario.solver.method = MethodKind::Dopri5;
    scenario.solver.rtol = Some(1e-10);
    scenario.solver.atol = Some(1e-12);
    let dopri = scenario.to_simulation()?.run()?;

    println!("signal                 unit    RK4 peak   DOPRI5 peak");
    for s in [
        Signal::SprungDisplacement,
        Signal::UnsprungDisplacement,
        Signal::SprungVelocity,
        Signal::SprungAcceleration,
    ] {
        println!(
            "{:<22} {:<6} {:>10.5} {:>12.5}",
            s.name(),
            s.unit(),
            rk4.summary(s).peak,
            dopri.summary(s).peak
        );
    }

    // The linear model has a closed form: compare at every output time.
    let car = preset("car")?.car;
    let worst = rk4
        .time
        .iter()
        .zip(rk4.get(Signal::SprungDisplacement))
        .map(|(&t, &x1)| {
            let exact = linear::exact_sine(&car, 0.15, 30.0, t).map_or(f64::NAN, |y| y[0]);
            (x1 - exact).abs()
        })
        .fold(0.0, f64::max);
    println!("\nlargest |x1 - exact| with RK4 at 0.005 s: {worst:.2e} m");
    Ok(())
}

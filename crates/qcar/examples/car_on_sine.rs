//! The README's library example: the study's car over its sine road, a peak and the ride
//! metrics. Run with `cargo run -p qcar --example car_on_sine`.

use qcar::metrics::{analyse, MetricsOptions};
use qcar::{Scenario, Signal};

fn main() -> Result<(), qcar::Error> {
    // The study's car on its sine road; by default linear, RK4 at 0.005 s for 5 s.
    let scenario = Scenario::from_toml(
        "[vehicle]\npreset = \"car\"\n[road]\ntype = \"sine\"\namplitude = 0.15\nomega = 30.0",
        "example",
    )?;
    let response = scenario.to_simulation()?.run()?;
    let a1 = response.summary(Signal::SprungAcceleration);
    println!("peak a1 {:.2} m/s^2 at {:.3} s", a1.peak, a1.peak_time);

    let ride = analyse(&response, &MetricsOptions::default())?;
    let (a_w, vdv) = (ride.comfort.a_w, ride.comfort.vdv);
    let rms_load = ride.road_holding.dynamic_load_rms;
    println!("a_w {a_w:.3} m/s^2, VDV {vdv:.3} m/s^1.75");
    println!("dynamic tyre load r.m.s. {rms_load:.0} N");
    Ok(())
}

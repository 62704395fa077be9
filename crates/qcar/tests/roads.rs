//! The road kinds: shapes against closed forms, rates against elevations, declared
//! discontinuities, scenario-file use and bad values.

use qcar::road::{BuiltRoad, Road, RoadSpec};
use qcar::{Error, Scenario};
use std::f64::consts::PI;
use std::path::PathBuf;

fn road(toml_text: &str) -> Result<BuiltRoad, Error> {
    let s = Scenario::from_toml(&format!("[road]\n{toml_text}"), "test")?;
    s.road.build("road")
}

fn field_of(r: Result<BuiltRoad, Error>) -> String {
    match r {
        Err(Error::Invalid { field, .. }) => field,
        other => panic!("expected an invalid-value error, got {other:?}"),
    }
}

/// A temporary file holding `text`, unique to this test.
fn temp_file(name: &str, text: &str) -> PathBuf {
    let p = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("qcar-roads-{}-{name}.csv", std::process::id()));
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn bumps_and_potholes_have_their_shapes() {
    // Cosine bump 0.1 m over 2 m at 4 m/s from t = 1 s: crossing takes 0.5 s.
    let b = road("type = \"bump\"\nheight = 0.1\nlength = 2.0\nspeed = 4.0\ntime = 1.0").unwrap();
    assert_eq!(b.elevation(0.99), 0.0);
    assert!((b.elevation(1.25) - 0.1).abs() < 1e-15);
    assert!((b.elevation(1.125) - 0.05).abs() < 1e-15);
    // r' = h pi sin(2 pi s) / T, peak h pi / T = 0.2 pi at a quarter.
    assert!((b.rate(1.125) - 0.2 * PI).abs() < 1e-12);
    assert_eq!(b.discontinuities(0.0, 10.0), vec![1.0, 1.5]);
    // Half-sine placed by distance: starts after 2 m at 4 m/s, i.e. t = 0.5 s.
    let h = road("type = \"bump\"\nshape = \"half-sine\"\nheight = 0.1\nlength = 2.0\nspeed = 4.0\ndistance = 2.0").unwrap();
    assert!((h.elevation(0.75) - 0.1).abs() < 1e-15);
    // r' jumps from 0 to h pi / T at the start.
    assert_eq!(h.rate(0.499), 0.0);
    assert!((h.rate(0.5) - 0.1 * PI / 0.5).abs() < 1e-12);
    let p = road("type = \"pothole\"\ndepth = 0.1\nlength = 2.0\nspeed = 4.0\ntime = 1.0").unwrap();
    assert!((p.elevation(1.25) + 0.1).abs() < 1e-15);
    assert!((p.elevation(1.1) + b.elevation(1.1)).abs() < 1e-15);
}

#[test]
fn ramp_rises_linearly_and_stays() {
    let r = road("type = \"ramp\"\nheight = 0.2\nlength = 1.0\nspeed = 2.0\ntime = 1.0").unwrap();
    assert_eq!(r.elevation(0.5), 0.0);
    assert!((r.elevation(1.25) - 0.1).abs() < 1e-15);
    assert_eq!(r.elevation(3.0), 0.2);
    assert!((r.rate(1.2) - 0.4).abs() < 1e-15);
    assert_eq!(r.rate(1.6), 0.0);
    assert_eq!(r.discontinuities(0.0, 5.0), vec![1.0, 1.5]);
}

#[test]
fn chirp_frequency_sweeps_from_start_to_end() {
    for sweep in ["linear", "exponential"] {
        let c = road(&format!(
            "type = \"chirp\"\namplitude = 0.02\nf_start = 1.0\nf_end = 8.0\nsweep_time = 10.0\nsweep = \"{sweep}\""
        ))
        .unwrap();
        let BuiltRoad::Chirp(ch) = &c else { panic!() };
        assert!((ch.phase(0.0).1 - 1.0).abs() < 1e-12);
        assert!((ch.phase(10.0).1 - 8.0).abs() < 1e-12);
        assert!((ch.phase(12.0).1 - 8.0).abs() < 1e-12);
        // Phase is the integral of 2 pi f: check by Simpson's rule over the sweep.
        let n = 2000;
        let h = 10.0 / n as f64;
        let f = |t: f64| ch.phase(t).1;
        let simpson: f64 = (0..n)
            .map(|i| {
                let a = i as f64 * h;
                h / 6.0 * (f(a) + 4.0 * f(a + 0.5 * h) + f(a + h))
            })
            .sum();
        assert!(
            (ch.phase(10.0).0 - 2.0 * PI * simpson).abs() < 1e-8,
            "{sweep}"
        );
    }
}

#[test]
fn an_exponential_chirp_between_equal_frequencies_is_a_constant_tone() {
    // The limit of the exponential law as f_end -> f_start: phi = 2 pi f t exactly, and
    // continuous in f_end (no cancellation just beside it).
    let tone = |f_end: f64| {
        let c = road(&format!(
            "type = \"chirp\"\namplitude = 0.02\nf_start = 2.0\nf_end = {f_end:?}\nsweep_time = 5.0\nsweep = \"exponential\""
        ))
        .unwrap();
        let BuiltRoad::Chirp(ch) = c else { panic!() };
        ch
    };
    let exact = tone(2.0);
    let near = tone(2.0 * (1.0 + 1e-13));
    for t in [0.0, 0.3, 2.5, 5.0, 7.0] {
        let want = 2.0 * PI * 2.0 * t;
        assert!(
            (exact.phase(t).0 - want).abs() <= 1e-12 * want.max(1.0),
            "{t}"
        );
        assert_eq!(exact.phase(t).1, 2.0);
        // d phi / d f_end is about pi t^2 / T, so 2e-13 Hz moves it by under 1e-11 rad.
        assert!(
            (near.phase(t).0 - want).abs() < 1e-11,
            "{t}: {}",
            near.phase(t).0
        );
        assert!((exact.elevation(t) - 0.02 * want.sin()).abs() < 1e-14);
    }
}

#[test]
fn every_road_rate_is_the_derivative_of_its_elevation() {
    let profile = temp_file(
        "smooth",
        "distance,elevation\n0,10\n1,10.02\n2,9.99\n3,10.05\n4,10.0\n",
    );
    let kinds = [
        "type = \"sine\"".to_string(),
        "type = \"bump\"\nshape = \"half-sine\"".into(),
        "type = \"bump\"".into(),
        "type = \"pothole\"".into(),
        "type = \"ramp\"".into(),
        "type = \"chirp\"".into(),
        "type = \"iso8608\"\nlength = 50.0\nfade_in = 2.0".into(),
        format!(
            "type = \"profile\"\nfile = {:?}\nspeed = 5.0",
            profile.display().to_string()
        ),
    ];
    for k in &kinds {
        let r = road(k).unwrap();
        let jumps = r.discontinuities(0.0, 10.0);
        for i in 1..400 {
            let t = 0.0123 + i as f64 * 0.02;
            let h = 1e-6;
            if jumps.iter().any(|&d| (d - t).abs() < 2.0 * h) {
                continue;
            }
            let numeric = (r.elevation(t + h) - r.elevation(t - h)) / (2.0 * h);
            let scale = 1e-4 * (1.0 + r.rate(t).abs());
            assert!(
                (numeric - r.rate(t)).abs() < scale,
                "{k} at t = {t}: {numeric} vs {}",
                r.rate(t)
            );
        }
    }
    std::fs::remove_file(profile).ok();
}

#[test]
fn measured_profile_is_relative_to_its_first_point_and_interpolates_its_rows() {
    let p = temp_file(
        "rows",
        "# a comment\ndistance [m],elevation [m]\n0,100.0\n\n1,100.1\n2,100.3\n4,100.3\n",
    );
    let r = road(&format!(
        "type = \"profile\"\nfile = {:?}\nspeed = 2.0",
        p.display().to_string()
    ))
    .unwrap();
    // Rows are hit exactly at t = x / v; offset removed.
    for (x, y) in [(0.0, 0.0), (1.0, 0.1), (2.0, 0.3), (4.0, 0.3)] {
        assert!((r.elevation(x / 2.0) - y).abs() < 1e-12, "x = {x}");
    }
    assert!((r.elevation(10.0) - 0.3).abs() < 1e-12);
    assert_eq!(r.rate(10.0), 0.0);
    assert_eq!(r.discontinuities(0.0, 10.0), vec![2.0]);
    std::fs::remove_file(p).ok();
}

#[test]
fn a_byte_order_mark_is_not_part_of_the_first_row() {
    for (name, text) in [
        ("bom-data", "\u{feff}0,1.0\n1,1.1\n2,1.3\n"),
        (
            "bom-header",
            "\u{feff}distance,elevation\n0,1.0\n1,1.1\n2,1.3\n",
        ),
    ] {
        let p = temp_file(name, text);
        let r = road(&format!(
            "type = \"profile\"\nfile = {:?}\nspeed = 1.0",
            p.display().to_string()
        ))
        .unwrap();
        // Three rows read: relative to the first elevation, 1.0.
        for (x, y) in [(0.0, 0.0), (1.0, 0.1), (2.0, 0.3)] {
            assert!((r.elevation(x) - y).abs() < 1e-12, "{name}: x = {x}");
        }
        std::fs::remove_file(p).ok();
    }
}

#[test]
fn measured_profile_errors_name_the_line() {
    let cases = [
        ("unsorted", "0,0\n1,0.1\n0.5,0.2\n", ":3", "sorted"),
        ("duplicate", "x,y\n0,0\n1,0.1\n1,0.2\n", ":4", "duplicate"),
        ("nan", "0,0\n1,NaN\n", ":2", "not finite"),
        ("inf", "0,0\ninf,0.1\n", ":2", "not finite"),
        ("text", "0,0\n1,abc\n", ":2", "not a number"),
        ("columns", "0,0\n1,0.1,7\n", ":2", "2 columns"),
        // A first row with one number is data with a typo, not a header.
        ("typo", "0,O.05\n1,0.1\n2,0.2\n", ":1", "not a number"),
    ];
    for (name, text, line, words) in cases {
        let p = temp_file(name, text);
        let e = road(&format!(
            "type = \"profile\"\nfile = {:?}",
            p.display().to_string()
        ))
        .unwrap_err();
        let Error::Parse { origin, message } = &e else {
            panic!("{name}: {e:?}")
        };
        assert!(origin.ends_with(line), "{name}: {origin}");
        assert!(message.contains(words), "{name}: {message}");
        std::fs::remove_file(p).ok();
    }
    let p = temp_file("short", "x,y\n0,0\n");
    assert!(matches!(
        road(&format!(
            "type = \"profile\"\nfile = {:?}",
            p.display().to_string()
        )),
        Err(Error::Parse { .. })
    ));
    std::fs::remove_file(p).ok();
    assert!(matches!(
        road("type = \"profile\"\nfile = \"/nonexistent/qcar/profile.csv\""),
        Err(Error::Invalid { .. })
    ));
}

#[test]
fn bad_road_values_are_rejected_with_the_field_named() {
    let cases = [
        ("type = \"bump\"\nspeed = -3.0", "road.speed"),
        ("type = \"bump\"\nlength = 0.0", "road.length"),
        ("type = \"bump\"\nheight = -0.1", "road.height"),
        ("type = \"bump\"\ntime = -1.0", "road.time"),
        (
            "type = \"bump\"\ndistance = 1.0\ntime = 1.0",
            "road.distance",
        ),
        ("type = \"pothole\"\ndepth = 0.0", "road.depth"),
        // Seeds stop at 2^53, however they are written.
        ("type = \"iso8608\"\nseed = 9007199254740993", "road.seed"),
        ("type = \"pothole\"\nspeed = 0.0", "road.speed"),
        ("type = \"ramp\"\nheight = 0.0", "road.height"),
        ("type = \"ramp\"\nlength = -2.0", "road.length"),
        ("type = \"ramp\"\ndistance = -2.0", "road.distance"),
        ("type = \"chirp\"\nf_start = 0.0", "road.f_start"),
        ("type = \"chirp\"\nf_end = -1.0", "road.f_end"),
        ("type = \"chirp\"\nsweep_time = 0.0", "road.sweep_time"),
        // Derived quantities that overflow or round to zero.
        (
            "type = \"chirp\"\nsweep = \"exponential\"\nf_start = 1e-300\nf_end = 1e300",
            "road.f_end",
        ),
        (
            "type = \"chirp\"\nf_end = 1e300\nsweep_time = 1e-300",
            "road.sweep_time",
        ),
        (
            "type = \"chirp\"\nf_end = 1e300\nsweep_time = 1e300",
            "road.sweep_time",
        ),
        (
            "type = \"sine\"\nspeed = 1e300\nwavelength = 1e-300",
            "road.speed",
        ),
        (
            "type = \"sine\"\nspeed = 1e-300\nwavelength = 1e300",
            "road.speed",
        ),
        (
            "type = \"ramp\"\nlength = 1e-300\nspeed = 1e300",
            "road.length",
        ),
        (
            "type = \"ramp\"\nlength = 1e300\nspeed = 1e-300",
            "road.length",
        ),
        (
            "type = \"ramp\"\ndistance = 1e300\nspeed = 1e-300",
            "road.length",
        ),
        (
            "type = \"bump\"\nlength = 1e-300\nspeed = 1e300",
            "road.length",
        ),
        (
            "type = \"pothole\"\nlength = 1e300\nspeed = 1e-300",
            "road.length",
        ),
        ("type = \"chirp\"\namplitude = nan", "road.amplitude"),
        ("type = \"iso8608\"\nclass = \"Z\"", "road.class"),
        ("type = \"iso8608\"\nspeed = -20.0", "road.speed"),
        ("type = \"iso8608\"\nlength = 0.0", "road.length"),
        ("type = \"iso8608\"\nlength = 1e9", "road.length"),
        ("type = \"iso8608\"\nn_min = 0.0", "road.n_min"),
        ("type = \"iso8608\"\nn_min = 1.0\nn_max = 0.5", "road.n_max"),
        ("type = \"iso8608\"\nfade_in = -1.0", "road.fade_in"),
        (
            "type = \"profile\"\nfile = \"x.csv\"\nspeed = 0.0",
            "road.speed",
        ),
    ];
    for (text, field) in cases {
        assert_eq!(field_of(road(text)), field, "{text}");
    }
    // Lower-case classes are accepted; unknown keys are not.
    assert!(road("type = \"iso8608\"\nclass = \"b\"\nlength = 20.0").is_ok());
    assert!(matches!(
        road("type = \"bump\"\nheigth = 0.1"),
        Err(Error::Parse { .. })
    ));
}

#[test]
fn kinds_list_every_variant() {
    for k in RoadSpec::KINDS {
        let s = Scenario::from_toml(&format!("[road]\ntype = \"{k}\"\nfile = \"x.csv\""), "t")
            .or_else(|_| Scenario::from_toml(&format!("[road]\ntype = \"{k}\""), "t"))
            .unwrap();
        assert_eq!(s.road.kind(), *k);
        assert!(!s.road.describe().is_empty());
    }
}

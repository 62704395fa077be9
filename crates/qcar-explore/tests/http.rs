//! The explorer's HTTP API as a client sees it: a server on a free loopback port, plain
//! HTTP/1.1 requests over TCP, and the answers compared with the library's own numbers.

use qcar::metrics::{analyse, MetricsOptions};
use qcar::Scenario;
use qcar_explore::api::plotted;
use qcar_explore::{serve, ExploreOptions, Running};
use serde_json::{json, Value};
use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::time::Duration;

fn start() -> Running {
    let options = ExploreOptions {
        port: 0,
        ..ExploreOptions::default()
    };
    serve(&options)
        .expect("binds a free loopback port")
        .spawn()
        .expect("starts its threads")
}

struct Answer {
    status: u16,
    headers: String,
    body: Vec<u8>,
}

impl Answer {
    fn json(&self) -> Value {
        serde_json::from_slice(&self.body).unwrap_or_else(|e| {
            panic!(
                "not JSON ({e}): {}",
                String::from_utf8_lossy(&self.body[..self.body.len().min(400)])
            )
        })
    }

    fn error_field(&self) -> Option<String> {
        self.json()["error"]["field"].as_str().map(str::to_string)
    }
}

/// One request, the raw `head` lines after the request line (each ending in CRLF).
fn raw(addr: SocketAddr, request_line: &str, head: &str, body: &[u8]) -> Answer {
    let mut s = TcpStream::connect(addr).expect("connects");
    s.set_read_timeout(Some(Duration::from_secs(30))).unwrap();
    let text = format!("{request_line}\r\nHost: {addr}\r\nConnection: close\r\n{head}\r\n");
    s.write_all(text.as_bytes()).unwrap();
    // A server that refuses a large body may close before it is all sent.
    let _ = s.write_all(body);
    let mut out = Vec::new();
    let _ = s.read_to_end(&mut out);
    let split = out
        .windows(4)
        .position(|w| w == b"\r\n\r\n")
        .unwrap_or_else(|| panic!("no header end in {:?}", String::from_utf8_lossy(&out)));
    let headers = String::from_utf8_lossy(&out[..split]).to_string();
    let status = headers
        .split(' ')
        .nth(1)
        .and_then(|c| c.parse().ok())
        .expect("a status code");
    Answer {
        status,
        headers,
        body: out[split + 4..].to_vec(),
    }
}

fn post(addr: SocketAddr, path: &str, body: &str) -> Answer {
    let head = format!(
        "Content-Type: application/json\r\nContent-Length: {}\r\n",
        body.len()
    );
    raw(
        addr,
        &format!("POST {path} HTTP/1.1"),
        &head,
        body.as_bytes(),
    )
}

fn get(addr: SocketAddr, path: &str) -> Answer {
    raw(addr, &format!("GET {path} HTTP/1.1"), "", b"")
}

/// What `qcar run --json` writes for `scenario` with `metrics`, by the library.
fn library_summary(scenario: &Value, metrics: &Value) -> Value {
    let s: Scenario = serde_json::from_value(scenario.clone()).expect("a scenario");
    let m: MetricsOptions = serde_json::from_value(metrics.clone()).expect("metrics options");
    let r = s.to_simulation().expect("valid").run().expect("runs");
    let mut v = qcar::io::summary_json(&r, s.name.as_deref());
    v["metrics"] = serde_json::to_value(analyse(&r, &m).expect("metrics")).unwrap();
    v
}

const SCENARIOS: &[&str] = &[
    r#"{}"#,
    r#"{"vehicle": {"preset": "car-nl", "k1": 25000}, "road": {"type": "sine", "amplitude": 0.05, "omega": 20}}"#,
    r#"{"vehicle": {"preset": "car", "tyre": "unilateral"}, "road": {"type": "bump", "height": 0.1, "speed": 10}, "solver": {"method": "dopri5", "rtol": 1e-8}, "duration": 3}"#,
    r#"{"vehicle": {"preset": "bus-nl", "form": "sign-preserving"}, "road": {"type": "step", "height": 0.1}, "duration": 4, "output_step": 0.01, "solver": {"step": 0.002}}"#,
    r#"{"vehicle": {"preset": "car"}, "road": {"type": "iso8608", "class": "D", "speed": 20, "seed": 7}, "duration": 10}"#,
    r#"{"vehicle": {"preset": "bus", "c1": 8000}, "road": {"type": "chirp"}, "solver": {"method": "exact", "step": 0.002}, "duration": 6}"#,
    r#"{"name": "ramp", "road": {"type": "ramp", "height": -0.05}, "vehicle": {"ct": 150}}"#,
    r#"{"road": {"type": "pothole", "depth": 0.04, "shape": "half-sine"}}"#,
];

#[test]
fn valid_requests_give_the_librarys_numbers() {
    let server = start();
    let addr = server.addr();
    for (i, text) in SCENARIOS.iter().enumerate() {
        let scenario: Value = serde_json::from_str(text).unwrap();
        let metrics = if i % 2 == 1 {
            json!({"comfort": {"weighting": "wd"}})
        } else {
            json!({})
        };
        let body = json!({"scenario": scenario, "metrics": metrics, "frf": {"points": 50, "weighted": true}});
        let a = post(addr, "/api/run", &body.to_string());
        assert_eq!(
            a.status,
            200,
            "{text}: {}",
            String::from_utf8_lossy(&a.body)
        );
        let v = a.json();
        assert_eq!(v["summary"], library_summary(&scenario, &metrics), "{text}");
        // The plotted signals are the response's, sample for sample, to the digits
        // the API gives them.
        let s: Scenario = serde_json::from_str(text).unwrap();
        let sim = s.to_simulation().unwrap();
        let r = sim.run().unwrap();
        let series = |name: &str, got: &Value, exact: &[f64]| {
            assert_eq!(*got, json!(plotted(exact)), "{text}: {name}");
            let peak = exact.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            let got = got.as_array().unwrap();
            assert_eq!(got.len(), exact.len());
            for (g, e) in got.iter().zip(exact) {
                let g = g.as_f64().unwrap();
                assert!(
                    (g - e).abs() <= 5e-7 * peak * (1.0 + 1e-12),
                    "{text}: {name}: {g} for {e}, peak {peak}"
                );
            }
        };
        series("time", &v["time"], &r.time);
        for sig in qcar_explore::api::PLOTTED {
            series(sig.name(), &v["signals"][sig.name()], r.get(sig));
        }
        // Modes and frequency response as `qcar modes` and `qcar frf` compute them.
        let modes = qcar::modal::modes(&sim.model.car).unwrap();
        assert_eq!(v["modes"], serde_json::to_value(&modes).unwrap(), "{text}");
        let opts = qcar::frf::FrfOptions {
            points: 50,
            weighted: true,
            ..Default::default()
        };
        let frf = qcar::frf::linear(&qcar::model::Model::linear(sim.model.car), &opts).unwrap();
        let col = |f: fn(&qcar::frf::FrfPoint) -> Option<f64>| -> Value {
            json!(frf.iter().map(f).collect::<Vec<_>>())
        };
        assert_eq!(v["frf"]["frequency"], col(|p| Some(p.frequency)));
        assert_eq!(
            v["frf"]["sprung_displacement"],
            col(|p| Some(p.sprung_displacement))
        );
        assert_eq!(
            v["frf"]["unsprung_displacement"],
            col(|p| Some(p.unsprung_displacement))
        );
        assert_eq!(
            v["frf"]["weighted_acceleration"],
            col(|p| p.weighted_acceleration)
        );
    }
    server.stop();
}

#[test]
fn the_exported_toml_reads_back_as_the_same_scenario() {
    let server = start();
    for text in SCENARIOS {
        let scenario: Value = serde_json::from_str(text).unwrap();
        let a = post(
            server.addr(),
            "/api/toml",
            &json!({"scenario": scenario}).to_string(),
        );
        assert_eq!(a.status, 200, "{text}");
        let toml = a.json()["toml"].as_str().expect("toml").to_string();
        let back = Scenario::from_toml(&toml, "export").expect("parses");
        let given: Scenario = serde_json::from_value(scenario).unwrap();
        assert_eq!(back, given, "{toml}");
        // And the page can import it again.
        let head = format!("Content-Length: {}\r\n", toml.len());
        let i = raw(
            server.addr(),
            "POST /api/import HTTP/1.1",
            &head,
            toml.as_bytes(),
        );
        assert_eq!(i.status, 200);
        let imported: Scenario = serde_json::from_value(i.json()["scenario"].clone()).unwrap();
        assert_eq!(imported, given);
    }
    server.stop();
}

#[test]
fn malformed_requests_get_4xx_naming_the_field_and_the_server_stays_up() {
    let server = start();
    let addr = server.addr();
    let corpus = include_str!("malformed.txt");
    let cases: Vec<(u16, Option<&str>, &str)> = corpus
        .lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
        .map(|l| {
            let mut parts = l.splitn(3, ' ');
            let status = parts.next().and_then(|s| s.parse().ok()).expect("a status");
            let field = parts.next().filter(|f| *f != "-");
            (status, field, parts.next().unwrap_or(""))
        })
        .collect();
    assert!(cases.len() > 40, "{} cases", cases.len());
    for (status, field, body) in cases {
        let a = post(addr, "/api/run", body);
        assert_eq!(
            a.status,
            status,
            "{body}: {}",
            String::from_utf8_lossy(&a.body)
        );
        let v = a.json();
        let message = v["error"]["message"]
            .as_str()
            .expect("a message")
            .to_string();
        assert!(!message.is_empty());
        if let Some(f) = field {
            assert_eq!(a.error_field().as_deref(), Some(f), "{body}: {message}");
            assert!(message.contains(f), "{body}: {message}");
        }
        assert_eq!(get(addr, "/api/meta").status, 200, "after {body}");
    }
    // The export checks the scenario as the run does.
    let a = post(
        addr,
        "/api/toml",
        r#"{"scenario": {"vehicle": {"k1": -5}}}"#,
    );
    assert_eq!(
        (a.status, a.error_field()),
        (400, Some("vehicle.k1".into()))
    );
    let head = "Content-Length: 23\r\n";
    let a = raw(
        addr,
        "POST /api/import HTTP/1.1",
        head,
        b"[vehicle]\nk1 = \"stiff\"\n",
    );
    assert_eq!(a.status, 400);
    assert!(a.json()["error"]["message"]
        .as_str()
        .unwrap()
        .contains("k1"));
    server.stop();
}

#[test]
fn bad_paths_methods_types_hosts_and_sizes_are_refused() {
    let server = start();
    let addr = server.addr();
    assert_eq!(get(addr, "/nowhere").status, 404);
    assert_eq!(get(addr, "/api/run").status, 405);
    let a = post(addr, "/api/meta", "{}");
    assert_eq!(a.status, 405);
    assert!(a.headers.to_ascii_lowercase().contains("allow: get"));
    assert_eq!(raw(addr, "DELETE /api/run HTTP/1.1", "", b"").status, 405);
    assert_eq!(
        raw(addr, "PUT / HTTP/1.1", "Content-Length: 0\r\n", b"").status,
        405
    );
    // A cross-site form can only send simple types: the API takes JSON alone.
    let a = raw(
        addr,
        "POST /api/run HTTP/1.1",
        "Content-Type: text/plain\r\nContent-Length: 2\r\n",
        b"{}",
    );
    assert_eq!(a.status, 415);
    // Another name for this machine (DNS rebinding) is refused.
    let mut s = TcpStream::connect(addr).unwrap();
    s.write_all(b"GET /api/meta HTTP/1.1\r\nHost: evil.example:80\r\nConnection: close\r\n\r\n")
        .unwrap();
    let mut out = String::new();
    let _ = s.read_to_string(&mut out);
    assert!(out.starts_with("HTTP/1.1 403"), "{out}");
    // Bodies beyond the limit, announced or not, are refused.
    let huge = vec![b' '; 200_000];
    let head = format!(
        "Content-Type: application/json\r\nContent-Length: {}\r\n",
        huge.len()
    );
    assert_eq!(
        raw(addr, "POST /api/run HTTP/1.1", &head, &huge).status,
        413
    );
    let head = "Content-Type: application/json\r\nContent-Length: 10000000000\r\n";
    assert_eq!(raw(addr, "POST /api/run HTTP/1.1", head, b"{}").status, 413);
    let mut chunked = Vec::new();
    for _ in 0..20 {
        chunked.extend_from_slice(b"2710\r\n");
        chunked.extend(std::iter::repeat_n(b' ', 10_000));
        chunked.extend_from_slice(b"\r\n");
    }
    chunked.extend_from_slice(b"0\r\n\r\n");
    let head = "Content-Type: application/json\r\nTransfer-Encoding: chunked\r\n";
    assert_eq!(
        raw(addr, "POST /api/run HTTP/1.1", head, &chunked).status,
        413
    );
    // Deeply nested JSON is an error, not a stack overflow.
    let deep = format!("{}{}", "[".repeat(10_000), "]".repeat(10_000));
    assert_eq!(post(addr, "/api/run", &deep).status, 400);
    // Not UTF-8.
    let head = "Content-Type: application/json\r\nContent-Length: 4\r\n";
    assert_eq!(
        raw(
            addr,
            "POST /api/run HTTP/1.1",
            head,
            &[0xff, 0xfe, 0x7b, 0x7d]
        )
        .status,
        400
    );
    // Garbage instead of HTTP: the connection is dropped or answered 4xx, the server lives.
    let mut s = TcpStream::connect(addr).unwrap();
    let _ = s.write_all(b"\x00\x01\x02 nonsense\r\n\r\n");
    let mut sink = Vec::new();
    let _ = s.read_to_end(&mut sink);
    // The page and its files are served, from the binary.
    let page = get(addr, "/");
    assert_eq!(page.status, 200);
    let html = String::from_utf8(page.body).unwrap();
    assert!(
        html.contains("/vendor/uPlot.iife.min.js") && !html.contains("http"),
        "no address outside the server"
    );
    for path in [
        "/app.js",
        "/style.css",
        "/vendor/uPlot.iife.min.js",
        "/vendor/uPlot.min.css",
        "/vendor/uPlot-LICENSE",
        "/favicon.svg",
    ] {
        let a = get(addr, path);
        assert_eq!(a.status, 200, "{path}");
        assert!(a
            .headers
            .contains("Content-Security-Policy: default-src 'self'"));
    }
    assert_eq!(get(addr, "/api/meta").status, 200);
    server.stop();
}

#[test]
fn concurrent_requests_are_all_answered_alike() {
    let server = start();
    let addr = server.addr();
    let body = json!({"scenario": {"vehicle": {"preset": "car-nl"}, "road": {"type": "bump"}}})
        .to_string();
    let expected = post(addr, "/api/run", &body).json()["summary"].clone();
    let threads: Vec<_> = (0..8)
        .map(|i| {
            let body = body.clone();
            std::thread::spawn(move || {
                let mut out = Vec::new();
                for j in 0..6 {
                    // Good and bad requests mixed.
                    if (i + j) % 3 == 0 {
                        let a = post(addr, "/api/run", r#"{"scenario": {"vehicle": {"k1": 0}}}"#);
                        assert_eq!(a.status, 400);
                    } else {
                        let a = post(addr, "/api/run", &body);
                        assert_eq!(a.status, 200);
                        out.push(a.json()["summary"].clone());
                    }
                }
                out
            })
        })
        .collect();
    for t in threads {
        for summary in t.join().expect("no client thread fails") {
            assert_eq!(summary, expected);
        }
    }
    server.stop();
}

#[test]
fn meta_lists_the_librarys_parameters_presets_and_road_kinds() {
    let server = start();
    let v = get(server.addr(), "/api/meta").json();
    let names: Vec<&str> = v["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["name"].as_str().unwrap())
        .collect();
    let expected: Vec<&str> = qcar::model::PARAMETERS.iter().map(|p| p.name).collect();
    assert_eq!(names, expected);
    let linear: Vec<&str> = v["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|p| p["linear"] == true)
        .map(|p| p["name"].as_str().unwrap())
        .collect();
    assert_eq!(linear, ["ms", "mus", "k1", "c1", "kt1", "ct"]);
    assert_eq!(
        v["presets"].as_array().unwrap().len(),
        qcar::model::PRESETS.len()
    );
    for (k, kind) in v["roads"].as_array().unwrap().iter().zip(qcar::road::KINDS) {
        assert_eq!(k["name"], kind.name);
        let fields: Vec<&str> = k["fields"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| f["name"].as_str().unwrap())
            .collect();
        assert_eq!(
            fields,
            kind.fields.iter().map(|f| f.name).collect::<Vec<_>>()
        );
    }
    assert_eq!(
        v["roads"].as_array().unwrap().len(),
        qcar::road::KINDS.len()
    );
    server.stop();
}

#[test]
fn beyond_loopback_no_file_is_read() {
    let options = ExploreOptions {
        host: "0.0.0.0".parse().unwrap(),
        port: 0,
        ..ExploreOptions::default()
    };
    let server = serve(&options).expect("binds").spawn().expect("starts");
    let addr = SocketAddr::from(([127, 0, 0, 1], server.addr().port()));
    let a = post(
        addr,
        "/api/run",
        r#"{"scenario": {"road": {"type": "profile", "file": "Cargo.toml"}}}"#,
    );
    assert_eq!((a.status, a.error_field()), (400, Some("road.type".into())));
    let v = get(addr, "/api/meta").json();
    let profile = v["roads"]
        .as_array()
        .unwrap()
        .iter()
        .find(|k| k["name"] == "profile")
        .unwrap();
    assert_eq!(profile["available"], false);
    server.stop();
}

#[test]
fn the_stepped_sine_response_is_the_librarys_at_a_bounded_number_of_frequencies() {
    let server = start();
    let body = json!({
        "scenario": {"vehicle": {"preset": "car-nl", "tyre": "unilateral"}},
        "frf": {"f_min": 0.5, "f_max": 20, "points": 500},
        "stepped": {"amplitude": 0.03},
    });
    let a = post(server.addr(), "/api/run", &body.to_string());
    assert_eq!(a.status, 200, "{}", String::from_utf8_lossy(&a.body));
    let v = a.json();
    let s: Scenario = serde_json::from_value(body["scenario"].clone()).unwrap();
    let model = s.to_simulation().unwrap().model;
    let opts = qcar::frf::FrfOptions {
        f_min: 0.5,
        f_max: 20.0,
        points: qcar_explore::api::Limits::default().max_stepped_frequencies,
        weighted: false,
    };
    let sine = qcar::frf::SteppedSineOptions {
        amplitude: 0.03,
        ..Default::default()
    };
    let points = qcar::frf::stepped_sine(&model, &opts, &sine).unwrap();
    let got = &v["frf_stepped"];
    assert_eq!(got["frequency"].as_array().unwrap().len(), opts.points);
    for (name, f) in [
        (
            "sprung_displacement",
            (|p| p.sprung_displacement) as fn(&qcar::frf::FrfPoint) -> f64,
        ),
        ("unsprung_displacement", |p| p.unsprung_displacement),
        ("tyre_force", |p| p.tyre_force),
    ] {
        assert_eq!(
            got[name],
            json!(points.iter().map(f).collect::<Vec<_>>()),
            "{name}"
        );
    }
    // Without the option there is none, and the linear response has all its points.
    let a = post(server.addr(), "/api/run", r#"{"frf": {"points": 500}}"#);
    assert_eq!(a.json()["frf_stepped"], Value::Null);
    assert_eq!(a.json()["frf"]["frequency"].as_array().unwrap().len(), 500);
    server.stop();
}

//! `qcar explore` as a user starts it: the address printed, the API's numbers those of
//! `qcar run --json`, its exported scenario runnable by `qcar run -c`.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn temp_dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("qcar-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The explorer, stopped when dropped.
struct Explorer {
    child: Child,
    addr: String,
}

impl Drop for Explorer {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn explore(args: &[&str]) -> Explorer {
    let mut child = Command::new(env!("CARGO_BIN_EXE_qcar"))
        .arg("explore")
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("qcar explore starts");
    // The line with the page's address (after the listening address, beyond loopback).
    let mut out = BufReader::new(child.stdout.take().expect("stdout"));
    let mut line = String::new();
    for _ in 0..3 {
        line.clear();
        out.read_line(&mut line).expect("a line");
        if line.contains("http://") {
            break;
        }
    }
    let addr = line
        .split("http://")
        .nth(1)
        .and_then(|r| r.split('/').next())
        .unwrap_or_else(|| panic!("no address in {line:?}"))
        .to_string();
    Explorer { child, addr }
}

fn post(addr: &str, path: &str, body: &str) -> (u16, serde_json::Value) {
    let mut s = TcpStream::connect(addr).expect("connects");
    write!(
        s,
        "POST {path} HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\nContent-Type: application/json\r\nContent-Length: {}\r\n\r\n{body}",
        body.len()
    )
    .unwrap();
    let mut out = String::new();
    s.read_to_string(&mut out).unwrap();
    let (head, body) = out.split_once("\r\n\r\n").expect("a header");
    let status = head.split(' ').nth(1).unwrap().parse().unwrap();
    (status, serde_json::from_str(body).expect("JSON"))
}

fn qcar(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_qcar"))
        .args(args)
        .output()
        .expect("qcar runs")
}

/// What `qcar run -c config --json out` writes.
fn run_json(config: &Path, out: &Path) -> serde_json::Value {
    let o = qcar(&[
        "run",
        "-c",
        config.to_str().unwrap(),
        "--json",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_str(&std::fs::read_to_string(out).unwrap()).unwrap()
}

#[test]
fn the_explorers_numbers_are_those_of_qcar_run_and_its_export_runs() {
    let server = explore(&["--no-open", "--port", "0"]);
    assert!(server.addr.starts_with("127.0.0.1:"), "{}", server.addr);
    let d = temp_dir("explore");
    for file in [
        "car-bump.toml",
        "car-sine.toml",
        "car-custom-symmetric.toml",
    ] {
        let path = repo().join("scenarios").join(file);
        let toml = std::fs::read_to_string(&path).unwrap();
        let scenario: serde_json::Value = {
            let s = qcar::Scenario::from_toml(&toml, file).unwrap();
            serde_json::to_value(&s).unwrap()
        };
        let body = serde_json::json!({"scenario": scenario}).to_string();
        let (status, answer) = post(&server.addr, "/api/run", &body);
        assert_eq!(status, 200, "{file}: {answer}");
        let ran = run_json(&path, &d.join(format!("{file}.json")));
        assert_eq!(answer["summary"], ran, "{file}");
        // The exported scenario runs to the same numbers.
        let (status, export) = post(&server.addr, "/api/toml", &body);
        assert_eq!(status, 200);
        let exported = d.join(format!("exported-{file}"));
        std::fs::write(&exported, export["toml"].as_str().unwrap()).unwrap();
        let ran_again = run_json(&exported, &d.join(format!("{file}.again.json")));
        assert_eq!(ran_again, ran, "{file}");
    }
}

#[test]
fn a_bad_flag_is_an_input_error_and_beyond_loopback_is_warned_about() {
    let o = qcar(&["explore", "--threads", "0", "--no-open"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--threads"));
    let o = qcar(&["explore", "--host", "nowhere", "--no-open"]);
    assert_eq!(o.status.code(), Some(2));
    let mut server = explore(&["--no-open", "--port", "0", "--host", "0.0.0.0"]);
    assert!(server.addr.starts_with("127.0.0.1:"), "{}", server.addr);
    let mut err = String::new();
    let mut stderr = server.child.stderr.take().unwrap();
    let mut buf = [0u8; 512];
    let n = stderr.read(&mut buf).unwrap();
    err.push_str(&String::from_utf8_lossy(&buf[..n]));
    assert!(
        err.contains("warning") && err.contains("not loopback"),
        "{err}"
    );
    let (status, _) = post(&server.addr, "/api/run", "{}");
    assert_eq!(status, 200);
}

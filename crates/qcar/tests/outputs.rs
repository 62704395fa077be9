#![cfg(unix)]
//! Outputs never destroy what is there: devices and pipes are written to, not replaced;
//! directories are refused; links keep pointing where they did; temporary files of
//! killed writers are cleared.

use qcar::io::{remove_stale_temporaries, target, temporary_path, write_text, Target};
use std::os::unix::fs::FileTypeExt;
use std::path::{Path, PathBuf};
use std::process::Command;

fn scratch(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("outputs-{name}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch folder");
    d
}

/// A character device like /dev/null (1, 3) made in the scratch folder, never the
/// machine's own; `None` where this user may not make devices.
fn null_device(d: &Path) -> Option<PathBuf> {
    let p = d.join("null");
    let made = Command::new("mknod")
        .arg(&p)
        .args(["c", "1", "3"])
        .status()
        .is_ok_and(|s| s.success());
    made.then_some(p)
}

#[test]
fn a_device_is_written_to_and_stays_a_device() {
    let d = scratch("device");
    let Some(dev) = null_device(&d) else {
        // Making a device needs root, which the tests are run as in CI.
        eprintln!("skipped: mknod is not permitted for this user");
        return;
    };
    assert_eq!(target("output", &dev).unwrap(), Target::Stream);
    write_text(&dev, "a,b\n1,2\n").expect("written to the device");
    let meta = std::fs::metadata(&dev).expect("still there");
    assert!(meta.file_type().is_char_device(), "still a device");
    assert_eq!(
        std::fs::read_dir(&d).unwrap().count(),
        1,
        "no temporary left"
    );
}

#[test]
fn a_pipe_is_written_to_and_stays_a_pipe() {
    let d = scratch("fifo");
    let fifo = d.join("pipe");
    assert!(Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success());
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read_to_string(fifo).expect("read the pipe"))
    };
    write_text(&fifo, "through the pipe\n").expect("written to the pipe");
    assert_eq!(reader.join().unwrap(), "through the pipe\n");
    let meta = std::fs::metadata(&fifo).expect("still there");
    assert!(meta.file_type().is_fifo(), "still a pipe");
}

#[test]
fn a_directory_is_refused_and_left_alone() {
    let d = scratch("dir");
    let inner = d.join("inner");
    std::fs::create_dir(&inner).unwrap();
    std::fs::write(inner.join("keep"), "x").unwrap();
    let e = write_text(&inner, "y").expect_err("a directory is no file");
    assert_eq!(e.field(), Some("output"));
    assert!(e.to_string().contains("this is a directory"), "{e}");
    assert_eq!(std::fs::read_to_string(inner.join("keep")).unwrap(), "x");
    // A path under a regular file cannot be made either.
    let file = d.join("file");
    std::fs::write(&file, "x").unwrap();
    let e = target("output", &file.join("out.csv")).expect_err("inside a file");
    assert!(e.to_string().contains("is a file"), "{e}");
}

#[test]
fn a_link_keeps_pointing_at_the_file_it_replaces() {
    let d = scratch("link");
    let real = d.join("real.csv");
    std::fs::write(&real, "old").unwrap();
    let link = d.join("link.csv");
    std::os::unix::fs::symlink(&real, &link).unwrap();
    write_text(&link, "new").unwrap();
    assert!(std::fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
    assert_eq!(std::fs::read_to_string(&real).unwrap(), "new");
}

#[test]
fn a_regular_file_is_replaced_whole_and_no_temporary_is_left() {
    let d = scratch("regular");
    let f = d.join("out.json");
    std::fs::write(&f, "old").unwrap();
    write_text(&f, "new").unwrap();
    assert_eq!(std::fs::read_to_string(&f).unwrap(), "new");
    assert_eq!(std::fs::read_dir(&d).unwrap().count(), 1);
    // A write that fails leaves the old file as it was, and no temporary.
    let e = qcar::io::write_atomic(&f, |_| Err(std::io::Error::other("disk full")));
    assert!(e.is_err());
    assert_eq!(std::fs::read_to_string(&f).unwrap(), "new");
    assert_eq!(std::fs::read_dir(&d).unwrap().count(), 1);
}

#[test]
fn temporaries_of_killed_writers_are_removed_and_live_ones_kept() {
    let d = scratch("stale");
    let out = d.join("sweep.csv");
    let ours = temporary_path(&out);
    let name = ours.file_name().unwrap().to_string_lossy().into_owned();
    assert_eq!(name, format!(".sweep.csv.qcar-{}.tmp", std::process::id()));
    // Above any process id Linux gives out (at most 2^22).
    let dead = d.join(".sweep.csv.qcar-4999999.tmp");
    // Process 1 always runs.
    let alive = d.join(".sweep.csv.qcar-1.tmp");
    let other = d.join(".other.csv.qcar-4999999.tmp");
    for p in [&dead, &alive, &other] {
        std::fs::write(p, "partial").unwrap();
    }
    remove_stale_temporaries(&out);
    assert!(!dead.exists(), "a killed writer's file is removed");
    assert!(alive.exists(), "a running writer's file is kept");
    assert!(other.exists(), "another target's file is kept");
    // A write of the target clears them too.
    std::fs::write(&dead, "partial").unwrap();
    write_text(&out, "rows").unwrap();
    assert!(!dead.exists());
}

#[test]
fn staged_files_move_into_place_together_or_not_at_all() {
    let d = scratch("staged");
    let (a, b) = (d.join("a.csv"), d.join("sub/b.csv"));
    std::fs::write(&a, "old a").unwrap();
    // The second file fails (a full disk, say): the first is left as it was.
    let mut s = qcar::io::Staged::default();
    s.write(&a, |w| std::io::Write::write_all(w, b"new a"))
        .unwrap();
    let e = s.write(&b, |_| {
        Err(std::io::Error::other("no space left on device"))
    });
    assert!(e.is_err());
    drop(s);
    assert_eq!(std::fs::read_to_string(&a).unwrap(), "old a");
    assert!(!b.exists());
    let left: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .flatten()
        .map(|e| e.file_name())
        .collect();
    assert_eq!(left.len(), 2, "a.csv and the made folder only: {left:?}");
    // Both written: both replaced.
    let mut s = qcar::io::Staged::default();
    s.write(&a, |w| std::io::Write::write_all(w, b"new a"))
        .unwrap();
    s.write(&b, |w| std::io::Write::write_all(w, b"new b"))
        .unwrap();
    assert_eq!(
        std::fs::read_to_string(&a).unwrap(),
        "old a",
        "not before the commit"
    );
    s.commit().unwrap();
    assert_eq!(std::fs::read_to_string(&a).unwrap(), "new a");
    assert_eq!(std::fs::read_to_string(&b).unwrap(), "new b");
}

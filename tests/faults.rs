//! Faults: outputs that cannot be written, a disk that fills, an interrupt during regress.
//! Each must end with a clear message, no partial file under a final name, and baselines
//! untouched.

use crate::common::*;
use std::path::Path;
use std::process::Command;

/// Every file below `dir`, as relative paths.
fn files(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    if let Ok(entries) = std::fs::read_dir(dir) {
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                out.extend(files(&p).into_iter().map(|f| format!("{}/{f}", e.file_name().to_string_lossy())));
            } else {
                out.push(e.file_name().to_string_lossy().into_owned());
            }
        }
    }
    out.sort();
    out
}

#[test]
fn an_output_directory_that_cannot_be_created_is_a_clear_error() {
    let dir = tempdir();
    let blocker = write(dir.path(), "afile", "not a directory");
    let out = format!("{blocker}/sub");
    let o = coati(&["run", scenario("akay2023-s1").to_str().unwrap(), "--planner", "astar", "--out", &out, "--no-rrd"]);
    assert_eq!(code(&o), 2);
    assert!(stderr(&o).contains(&format!("{out}: cannot create the output directory")), "{}", stderr(&o));
}

#[test]
fn a_full_disk_leaves_no_partial_file_under_a_final_name() {
    let dir = tempdir();
    let out = dir.path().join("out");
    std::fs::create_dir(&out).unwrap();
    // A file size limit of 4 KiB, with SIGXFSZ ignored so that writes fail with EFBIG, as
    // they would on a full disk. The A* plan of akay2023-s1 is larger than that.
    let cmd = format!(
        "ulimit -f 4; trap '' XFSZ; exec '{}' run '{}' --planner astar --out '{}' --no-rrd",
        env!("CARGO_BIN_EXE_coati"),
        scenario("akay2023-s1").display(),
        out.display()
    );
    let o = Command::new("bash").args(["-c", &cmd]).output().unwrap();
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(stderr(&o).contains("akay2023-s1-astar-s1.plan.json: cannot write: File too large"), "{}", stderr(&o));
    assert_eq!(files(&out), Vec::<String>::new(), "nothing, not even a temporary file, is left");
}

#[test]
fn an_interrupt_during_regress_writes_no_results_and_no_baselines() {
    let dir = tempdir();
    let root = root();
    let mut suite = String::new();
    for seed in 1..=6 {
        suite.push_str(&format!("[[run]]\nscenario = \"{}/scenarios/seed12.toml\"\nplanner = \"coa\"\nname = \"slow{seed}\"\nseeds = [{seed}]\n\n", root.display()));
    }
    let s = write(dir.path(), "suite.toml", &suite);
    let base = dir.path().join("baselines");
    std::fs::create_dir(&base).unwrap();
    let out = dir.path().join("out");
    let mut run = Running::start(
        dir.path(),
        &[
            "regress",
            "--suite",
            &s,
            "--baseline",
            base.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--bless",
            "--rrd",
            "all",
            "--summary",
            dir.path().join("summary.md").to_str().unwrap(),
        ],
    );
    run.wait_for("regress: running 6 runs");
    run.signal("INT");
    let (code, _, err) = run.finish();
    assert_eq!(code, 130, "{err}");
    assert!(
        err.contains("coati: interrupted by SIGINT after ")
            && err.contains("of 6 runs; no results, JUnit file, summary or baseline was written"),
        "{err}"
    );
    assert_eq!(files(&base), Vec::<String>::new(), "the baselines are untouched");
    assert!(!out.join("results.json").exists() && !dir.path().join("summary.md").exists());
    assert!(files(&out).iter().all(|f| !f.starts_with('.')), "no temporary file is left: {:?}", files(&out));
    assert!(files(&out).iter().all(|f| !f.ends_with(".rrd") || f.starts_with("slow")), "{:?}", files(&out));
}

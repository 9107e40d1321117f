//! The script corpus: every `tests/scripts/good/*.in` must run and print
//! exactly its `.out` file; every `tests/scripts/bad/*.in` must fail with the
//! error message and the line:column its header states:
//!
//! ```text
//! # expect-error: unknown command 'atom_stlye'
//! # expect-at: 3:1          (or FILE:LINE:COL for an included file)
//! ```
//!
//! A `NAME.args` file beside a script holds extra command-line arguments.

use std::path::{Path, PathBuf};
use std::process::Command;

fn corpus(dir: &str) -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/scripts")
        .join(dir);
    let mut files: Vec<_> = std::fs::read_dir(&root)
        .unwrap_or_else(|e| panic!("{}: {e}", root.display()))
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "in"))
        .collect();
    files.sort();
    files
}

fn run(script: &Path) -> (i32, String, String) {
    let dir = script.parent().unwrap();
    let name = script.file_name().unwrap().to_str().unwrap();
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_talus"));
    cmd.current_dir(dir).args(["-in", name, "-log", "none"]);
    cmd.env("TALUS_TEST_VALUE", "from-the-environment");
    let args_file = script.with_extension("args");
    if let Ok(extra) = std::fs::read_to_string(&args_file) {
        cmd.args(extra.split_whitespace());
    }
    let out = cmd.output().expect("talus runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Screen output without what depends on the clock.
fn stable(text: &str) -> String {
    talus::run::summary::without_clock(text)
}

#[test]
fn good_scripts_print_what_they_should() {
    let scripts = corpus("good");
    assert!(
        scripts.len() >= 8,
        "the good corpus has {} scripts",
        scripts.len()
    );
    let mut failures = Vec::new();
    for script in scripts {
        let expected = std::fs::read_to_string(script.with_extension("out"))
            .unwrap_or_else(|_| panic!("{} has no .out file", script.display()));
        let (code, stdout, stderr) = run(&script);
        let got = stable(&stdout);
        if code != 0 || got != expected {
            failures.push(format!(
                "{}: exit {code}\n--- expected\n{expected}--- got\n{got}--- stderr\n{stderr}",
                script.display()
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

fn header(text: &str, key: &str) -> Option<String> {
    text.lines()
        .find_map(|l| l.strip_prefix(&format!("# {key}:")))
        .map(|v| v.trim().to_string())
}

#[test]
fn bad_scripts_fail_with_their_stated_error() {
    let scripts = corpus("bad");
    assert!(
        scripts.len() >= 40,
        "the bad corpus has {} scripts",
        scripts.len()
    );
    let mut failures = Vec::new();
    for script in scripts {
        let text = std::fs::read_to_string(&script).unwrap();
        let name = script.file_name().unwrap().to_str().unwrap().to_string();
        let message =
            header(&text, "expect-error").unwrap_or_else(|| panic!("{name}: no expect-error"));
        let at = header(&text, "expect-at").unwrap_or_else(|| panic!("{name}: no expect-at"));
        let (code, stdout, stderr) = run(&script);
        let all = format!("{stdout}{stderr}");
        let first_error = all.lines().find(|l| l.starts_with("ERROR")).unwrap_or("");
        // `expect-at` is LINE:COL in the script itself, or FILE:LINE:COL.
        let place = if at.matches(':').count() == 2 {
            at.clone()
        } else {
            format!("{name}:{at}")
        };
        let located = all.contains(&format!("--> {place}\n"));
        let carets = all
            .lines()
            .any(|l| l.trim_start().starts_with('|') && l.contains('^'));
        if code != 1
            || !first_error.contains(&message)
            || !located
            || !carets
            || all.contains("panicked")
        {
            failures.push(format!(
                "{name}: exit {code}, wanted '{message}' at {at}\n{all}"
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

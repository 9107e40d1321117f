//! No input makes talus panic: random and mutated scripts are fed to the
//! interpreter (reader, lexer, substitution, expressions, commands).
//! `TALUS_FUZZ_CASES` sets the number of cases (CI: a few hundred; the
//! benchmark script runs 100,000).

use std::path::Path;
use talus::input::source::SourceFile;
use talus::output::console::{Capture, Console};
use talus::simulation::{Options, Simulation};

/// xorshift64*: small, seeded, reproducible.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

const PIECES: &[&str] = &[
    "$",
    "${",
    "}",
    "$(",
    ")",
    "(",
    "\"",
    "'",
    "\"\"\"",
    "&",
    "\n",
    "#",
    " ",
    "v_a",
    "c_x[1]",
    "f_y[2][3]",
    "1e308",
    "-1e-308",
    "0/0",
    "^",
    "%",
    "&&",
    "||",
    "|^",
    "!",
    "==",
    "<=",
    "sqrt(-1)",
    "ln(0)",
    "ramp(1,2)",
    "count(all)",
    "xcm(all,x)",
    "variable",
    "index",
    "loop",
    "equal",
    "string",
    "format",
    "atom",
    "next",
    "jump SELF",
    "label",
    "if",
    "then",
    "elif",
    "else",
    "print",
    "include",
    "clear",
    "echo both",
    "log none",
    "units si",
    "region",
    "block",
    "dimension 2",
    "boundary p p f",
    "\u{e9}",
    "\t",
    "9999999999999999999999",
    "pad",
    "delete",
];

fn corpus() -> Vec<String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/scripts");
    let mut out = Vec::new();
    for dir in ["good", "bad"] {
        if let Ok(entries) = std::fs::read_dir(root.join(dir)) {
            let mut paths: Vec<_> = entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
            paths.sort();
            for p in paths
                .into_iter()
                .filter(|p| p.extension().is_some_and(|x| x == "in"))
            {
                // Scripts that create atoms or run steps are left out: a
                // mutated count (a lattice spacing, a step count) turns them
                // into hour-long or memory-filling runs, not parser tests.
                match std::fs::read_to_string(p) {
                    Ok(text) if !text.contains("create_atoms") && !text.contains("run ") => {
                        out.push(text)
                    }
                    _ => {}
                }
            }
        }
    }
    out
}

fn mutate(rng: &mut Rng, base: &str) -> String {
    let mut s: Vec<char> = base.chars().collect();
    for _ in 0..1 + rng.below(6) {
        let at = rng.below(s.len() + 1);
        match rng.below(3) {
            0 if !s.is_empty() => {
                let end = (at + rng.below(8)).min(s.len());
                s.drain(at.min(end)..end);
            }
            1 => {
                let piece = PIECES[rng.below(PIECES.len())];
                for (k, c) in piece.chars().enumerate() {
                    s.insert((at + k).min(s.len()), c);
                }
            }
            _ => {
                let c = char::from(32 + rng.below(95) as u8);
                s.insert(at.min(s.len()), c);
            }
        }
    }
    s.into_iter().collect()
}

fn random_script(rng: &mut Rng) -> String {
    (0..1 + rng.below(30))
        .map(|_| PIECES[rng.below(PIECES.len())])
        .collect::<Vec<_>>()
        .join(" ")
}

#[test]
fn random_and_mutated_scripts_never_panic() {
    let cases: usize = std::env::var("TALUS_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(400);
    let dir = std::env::temp_dir().join(format!("talus-fuzz-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // Scripts may write files (print file, log): keep them in a scratch dir.
    std::env::set_current_dir(&dir).unwrap();
    let corpus = corpus();
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    for case in 0..cases {
        let text = if corpus.is_empty() || rng.below(4) == 0 {
            random_script(&mut rng)
        } else {
            let pick = rng.below(corpus.len());
            mutate(&mut rng, &corpus[pick])
        };
        let options = Options {
            command_limit: Some(2_000),
            ..Options::default()
        };
        let mut sim = Simulation::new(Console::new(Some(Box::new(Capture::default()))), options);
        let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            let _ = sim.run_file(SourceFile::new("fuzz.in", &text));
        }));
        assert!(outcome.is_ok(), "case {case} panicked on:\n{text}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

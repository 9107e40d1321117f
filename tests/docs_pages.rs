//! Documentation moves with code: every command and style the registries
//! know has its page in docs/commands/ (styles as `fix_<style>.md`,
//! `pair_<style>.md`, `compute_<style>.md`, `dump_<style>.md`, with '/' written '_').

use std::path::Path;

fn page(name: &str) -> bool {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("docs/commands")
        .join(format!("{}.md", name.replace('/', "_")))
        .is_file()
}

#[test]
fn every_command_and_style_has_a_page() {
    let mut missing: Vec<String> = Vec::new();
    for c in talus::commands::registry::COMMANDS {
        if !page(c.name) {
            missing.push(c.name.to_string());
        }
    }
    for p in talus::styles::pair::registry::PAIR_STYLES {
        if !page(&format!("pair_{}", p.name)) {
            missing.push(format!("pair_style {}", p.name));
        }
    }
    for f in talus::styles::fix::registry::FIX_STYLES {
        if !page(&format!("fix_{}", f.name)) {
            missing.push(format!("fix {}", f.name));
        }
    }
    for c in talus::styles::compute::registry::COMPUTE_STYLES {
        if !page(&format!("compute_{}", c.name)) {
            missing.push(format!("compute {}", c.name));
        }
    }
    for d in talus::styles::dump::registry::DUMP_STYLES {
        if !page(&format!("dump_{}", d.name)) {
            missing.push(format!("dump {}", d.name));
        }
    }
    assert!(
        missing.is_empty(),
        "no docs/commands page for: {}",
        missing.join(", ")
    );
}

//! The `talus` executable: see `talus -h`.

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    std::process::exit(talus::cli::main_with_args(&args));
}

fn main() {
    std::process::exit(rfx::cli::main());
}

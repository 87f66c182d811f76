fn main() {
    std::process::exit(aerodeck::cli::main());
}

fn main() {
    std::process::exit(humanoidc::cli::main());
}

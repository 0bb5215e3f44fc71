fn main() {
    // Rust ignores SIGPIPE, so a closed pipe (`humanoidc nlp SPEC | head`)
    // makes println! panic; a command-line tool should just stop.
    #[cfg(unix)]
    // SAFETY: called first in main, before any other thread exists; it only
    // sets the signal's disposition back to the default.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    std::process::exit(humanoidc::cli::main());
}

fn main() -> std::process::ExitCode {
    ghv_harness::cli::main()
}

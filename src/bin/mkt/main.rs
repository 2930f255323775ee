//! `mkt`: the MKT-GMM command line. It parses arguments, reads files, calls the core and
//! writes the result; nothing else.

#[cfg(target_arch = "wasm32")]
fn main() {}

#[cfg(not(target_arch = "wasm32"))]
fn main() {
    std::process::exit(0)
}

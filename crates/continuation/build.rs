//! Links the system OpenBLAS (from Debian's libopenblas-dev) when the `lapack` feature is
//! on; the default build needs no system library.
fn main() {
    if std::env::var_os("CARGO_FEATURE_LAPACK").is_some() {
        println!("cargo:rustc-link-lib=dylib=openblas");
    }
}

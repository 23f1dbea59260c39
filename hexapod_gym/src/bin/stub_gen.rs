//! Prints the stub of `hexapod_gym._core`, generated from the binding's
//! `#[gen_stub_*]` registrations, to stdout or to the path given.
//!
//! `make stub` writes it to `hexapod_gym/python/hexapod_gym/_core.pyi` (through
//! ruff's formatter); `make lint` checks that file is what this prints.

use std::io::Write;

fn main() -> pyo3_stub_gen::Result<()> {
    let info = _core::stub_info()?;
    let module = info
        .modules
        .get("hexapod_gym._core")
        .ok_or_else(|| std::io::Error::other("nothing is registered for hexapod_gym._core"))?;
    let text = module.format_with_config(info.config.use_type_statement);
    match std::env::args_os().nth(1) {
        Some(path) => std::fs::write(path, text)?,
        None => std::io::stdout().write_all(text.as_bytes())?,
    }
    Ok(())
}

//! The off reader and mesh validation, on any bytes.
#![no_main]

mod common;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = common::read(data, g1cc::mesh::io::MeshFormat::Off);
});

#![allow(dead_code)] // shared by the targets: the readers use only `read`
//! What every fuzz target does with its input: read it as a mesh file of one format, and, when
//! it is a mesh, go as far as a user would. A panic, an abort, a hang (libFuzzer's timeout) or
//! a failed assertion here is a finding; an error is the expected answer to most inputs.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use g1cc::export::{save_surface, SaveOptions};
use g1cc::mesh::io::{build_mesh, parse_bytes, MeshFormat};
use g1cc::mesh::Mesh;
use g1cc::patches::{BuildOptions, Scheme, Surface};
use g1cc::schemes::g1::Strategy;

const INPUT: &str = "fuzz-input";

/// The mesh of `data` read as `format`, or `None` after checking that the error has a message.
pub fn read(data: &[u8], format: MeshFormat) -> Option<Mesh> {
    let built = parse_bytes(data, format, Path::new(INPUT)).and_then(|parsed| build_mesh(parsed, Path::new(INPUT), true));
    match built {
        Ok((mesh, _)) => {
            let _ = g1cc::mesh::statistics::statistics(&mesh);
            Some(mesh)
        }
        Err(error) => {
            assert!(!error.to_string().is_empty());
            None
        }
    }
}

/// A folder of this process's own for the files written.
fn folder() -> &'static PathBuf {
    static FOLDER: OnceLock<PathBuf> = OnceLock::new();
    FOLDER.get_or_init(|| {
        let path = std::env::temp_dir().join(format!("g1cc-fuzz-{}", std::process::id()));
        std::fs::create_dir_all(&path).expect("a temporary folder for the fuzzer's files");
        path
    })
}

/// A `nan` or `inf` word in a text file: what the writers promise never to write.
fn has_non_finite_word(text: &[u8]) -> bool {
    let word = |i: usize| text.get(i).is_some_and(|c| c.is_ascii_alphabetic());
    let lower: Vec<u8> = text.to_ascii_lowercase();
    [&b"nan"[..], &b"inf"[..]].iter().any(|needle| {
        lower.windows(3).enumerate().any(|(i, w)| w == *needle && (i == 0 || !word(i - 1)) && !word(i + 3))
    })
}

/// Surfaces of more patches than this are not written (each write of each format would take
/// most of a second under the sanitizer).
const WRITTEN_PATCHES: usize = 256;

/// Both surfaces of a small mesh, evaluated on every patch and written in every format: each
/// write succeeds or is refused with nothing left behind; exact formats of a finite cage
/// (coordinates below 1e100) always succeed; text files never hold `nan` or `inf`.
pub fn build_evaluate_and_save(mesh: &Mesh) {
    let finite_cage = mesh.positions().iter().flatten().all(|x| x.is_finite() && x.abs() < 1e100);
    for scheme in [Scheme::Acc3, Scheme::G1(Strategy::CS_S)] {
        let Ok(surface) = Surface::build(mesh, BuildOptions { scheme, ..Default::default() }) else { continue };
        let patches = surface.patches();
        for patch in 0..patches.patch_count() {
            let point = patches.evaluate(patch, 0.3, 0.6, 2);
            assert!(!finite_cage || point.p.iter().chain(&point.pu).chain(&point.pv).all(|x| x.is_finite()), "patch {patch}");
        }
        if patches.patch_count() > WRITTEN_PATCHES {
            continue;
        }
        for extension in ["step", "igs", "xml", "bv", "vtu", "obj", "ply", "stl", "glb"] {
            let path = folder().join(format!("surface.{extension}"));
            let options = SaveOptions { samples: 2, ..Default::default() };
            match save_surface(&surface, &path, &options) {
                Ok(()) => {
                    let bytes = std::fs::read(&path).expect("the file just written");
                    let text = matches!(extension, "step" | "igs" | "xml" | "bv" | "vtu" | "obj");
                    assert!(!text || !has_non_finite_word(&bytes), "{extension}: a non-finite number written");
                    std::fs::remove_file(&path).expect("remove the file written");
                }
                Err(error) => {
                    assert!(!path.exists(), "{extension}: refused, yet a file was left: {error}");
                    let exact = matches!(extension, "step" | "igs" | "xml" | "bv" | "vtu");
                    assert!(!(finite_cage && exact), "{extension}: a finite cage refused: {error}");
                }
            }
        }
    }
}

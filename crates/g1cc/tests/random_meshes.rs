//! Property test: random valid cages through both surfaces, evaluation and every writer.
//!
//! A cage is a grid of cells (open, a cylinder or a torus) whose cells are quads, pairs of
//! triangles or hexagons (two cells merged, so that vertices of valence 3 and 2 appear), with a
//! hole, creases and corners, scaled by 10^e for e in [-250, 250]. The promise of
//! docs/reliability.md: a mesh or an error; a surface of each scheme or an error; finite points
//! and derivatives; every exact format written, every tessellated one written or refused with
//! nothing left behind, and no text file holding `nan` or `inf`. The same property, through
//! Python and with every number of every file read back, is `tests/test_random_meshes.py`.

use std::path::Path;

use g1cc::export::{save_surface, SaveOptions};
use g1cc::mesh::{Corner, Crease, Mesh, PolygonMesh};
use g1cc::patches::{BuildOptions, Scheme, Surface};
use g1cc::schemes::g1::Strategy as G1Strategy;
use proptest::prelude::*;
use proptest::strategy::ValueTree;

/// What a cage is drawn from (see the module doc).
#[derive(Clone, Debug)]
struct CageRecipe {
    closure: u8,
    columns: usize,
    rows: usize,
    cells: Vec<u8>,
    jitter: Vec<f64>,
    exponent: i32,
    creases: Vec<(prop::sample::Index, u8)>,
    corners: Vec<prop::sample::Index>,
    hole: Option<prop::sample::Index>,
}

fn recipes() -> impl Strategy<Value = CageRecipe> {
    (0u8..3, 1usize..7, 1usize..6).prop_flat_map(|(closure, columns, rows)| {
        let (columns, rows) = (if closure > 0 { columns.max(3) } else { columns }, if closure == 2 { rows.max(3) } else { rows });
        (
            Just((closure, columns, rows)),
            proptest::collection::vec(0u8..6, columns * rows),
            proptest::collection::vec(-0.2f64..0.2, 3 * (columns + 1) * (rows + 1)),
            -250i32..250,
            proptest::collection::vec((any::<prop::sample::Index>(), 0u8..5), 0..4),
            proptest::collection::vec(any::<prop::sample::Index>(), 0..2),
            proptest::option::of(any::<prop::sample::Index>()),
        )
            .prop_map(|((closure, columns, rows), cells, jitter, exponent, creases, corners, hole)| CageRecipe {
                closure,
                columns,
                rows,
                cells,
                jitter,
                exponent,
                creases,
                corners,
                hole,
            })
    })
}

/// The cage a recipe describes.
fn cage(recipe: &CageRecipe) -> PolygonMesh {
    let (wrap_u, wrap_v) = (recipe.closure > 0, recipe.closure == 2);
    let (columns, rows) = (recipe.columns, recipe.rows);
    let vertex_columns = if wrap_u { columns } else { columns + 1 };
    let vertex_rows = if wrap_v { rows } else { rows + 1 };
    let vertex = |i: usize, j: usize| ((i % vertex_columns) + vertex_columns * (j % vertex_rows)) as u32;
    let scale = 10f64.powi(recipe.exponent);
    let mut positions = Vec::new();
    for j in 0..vertex_rows {
        for i in 0..vertex_columns {
            let (a, b) = (std::f64::consts::TAU * i as f64 / columns as f64, std::f64::consts::TAU * j as f64 / rows as f64);
            let p = match recipe.closure {
                2 => [(3.0 + b.cos()) * a.cos(), (3.0 + b.cos()) * a.sin(), b.sin()],
                1 => [a.cos(), a.sin(), j as f64 / rows as f64],
                _ => [a, b, 0.0],
            };
            let k = 3 * positions.len();
            positions.push([0, 1, 2].map(|c| (p[c] + recipe.jitter[k + c]) * scale));
        }
    }
    let mut faces: Vec<Vec<u32>> = Vec::new();
    let mut used = vec![false; columns * rows];
    for j in 0..rows {
        for i in 0..columns {
            if used[i + columns * j] {
                continue;
            }
            used[i + columns * j] = true;
            let quad = vec![vertex(i, j), vertex(i + 1, j), vertex(i + 1, j + 1), vertex(i, j + 1)];
            let right = if wrap_u { (i + 1) % columns } else { i + 1 };
            match recipe.cells[i + columns * j] {
                4 if right < columns && !used[right + columns * j] && columns > 2 => {
                    used[right + columns * j] = true;
                    faces.push(vec![vertex(i, j), vertex(i + 1, j), vertex(i + 2, j), vertex(i + 2, j + 1), vertex(i + 1, j + 1), vertex(i, j + 1)]);
                }
                3 => faces.extend([vec![quad[0], quad[1], quad[2]], vec![quad[0], quad[2], quad[3]]]),
                _ => faces.push(quad),
            }
        }
    }
    let mut polygons = PolygonMesh::from_faces(positions, &faces);
    let mut edges: Vec<[u32; 2]> = faces
        .iter()
        .flat_map(|f| (0..f.len()).map(move |k| { let (a, b) = (f[k], f[(k + 1) % f.len()]); [a.min(b), a.max(b)] }))
        .collect();
    edges.sort_unstable();
    edges.dedup();
    let sharpness = [0.0, 0.5, 1.0, 2.3, 10.0];
    polygons.features.creases = recipe.creases.iter().map(|(at, s)| Crease { vertices: *at.get(&edges), sharpness: sharpness[*s as usize] }).collect();
    polygons.features.creases.sort_by_key(|c| c.vertices);
    polygons.features.creases.dedup_by_key(|c| c.vertices);
    let used_vertices: Vec<u32> = edges.iter().map(|e| e[0]).collect();
    polygons.features.corners = recipe.corners.iter().map(|at| Corner { vertex: *at.get(&used_vertices), sharpness: 10.0 }).collect();
    polygons.features.corners.sort_by_key(|c| c.vertex);
    polygons.features.corners.dedup_by_key(|c| c.vertex);
    polygons.features.holes = recipe.hole.iter().filter(|_| faces.len() > 1).map(|at| at.index(faces.len()) as u32).collect();
    polygons
}

/// A `nan` or `inf` word (not part of a longer word) in a written text file.
fn has_non_finite_word(text: &str) -> bool {
    text.to_ascii_lowercase().split(|c: char| !c.is_ascii_alphabetic()).any(|word| word == "nan" || word == "inf" || word == "infinity")
}

fn check_surface(surface: &Surface, folder: &Path) {
    let patches = surface.patches();
    for patch in 0..patches.patch_count() {
        let point = patches.evaluate(patch, 0.3, 0.6, 2);
        assert!(point.p.iter().chain(&point.pu).chain(&point.pv).chain(&point.puu).all(|x| x.is_finite()), "patch {patch}");
    }
    for extension in ["step", "igs", "xml", "bv", "vtu", "obj", "ply", "stl", "glb"] {
        let path = folder.join(format!("surface.{extension}"));
        match save_surface(surface, &path, &SaveOptions { samples: 2, ..Default::default() }) {
            Ok(()) => {
                let bytes = std::fs::read(&path).unwrap();
                if matches!(extension, "step" | "igs" | "xml" | "bv" | "vtu" | "obj") {
                    assert!(!has_non_finite_word(&String::from_utf8_lossy(&bytes)), "{extension}: a non-finite number written");
                }
                std::fs::remove_file(&path).unwrap();
            }
            Err(error) => {
                // Only a tessellation may be refused: a degenerate sample's curvature, or a
                // number beyond single precision in STL and glTF.
                assert!(matches!(extension, "obj" | "ply" | "stl" | "glb"), "{extension}: {error}");
                assert!(!path.exists(), "{extension}: refused, yet a file was left");
            }
        }
    }
    assert_eq!(std::fs::read_dir(folder).unwrap().count(), 0, "a temporary file was left behind");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn random_cages_build_evaluate_and_write_only_finite_numbers(recipe in recipes()) {
        let folder = tempfile::tempdir().unwrap();
        if let Ok(mesh) = Mesh::new(cage(&recipe)) {
            for scheme in [Scheme::Acc3, Scheme::G1(G1Strategy::CS_S)] {
                if let Ok(surface) = Surface::build(&mesh, BuildOptions { scheme, ..Default::default() }) {
                    check_surface(&surface, folder.path());
                }
            }
        }
    }
}

#[test]
fn most_random_cages_reach_the_writers() {
    // The recipes must mostly give meshes both schemes build, or the property test would test
    // little: a fixed sample of them (proptest's deterministic runner).
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let (mut built, total) = (0, 40);
    for _ in 0..total {
        let recipe = recipes().new_tree(&mut runner).unwrap().current();
        let both = Mesh::new(cage(&recipe)).is_ok_and(|mesh| {
            [Scheme::Acc3, Scheme::G1(G1Strategy::CS_S)].into_iter().all(|scheme| Surface::build(&mesh, BuildOptions { scheme, ..Default::default() }).is_ok())
        });
        built += both as usize;
    }
    assert!(built * 10 >= total * 6, "{built} of {total} random cages built both surfaces");
}

//! The raw polygon mesh: positions, faces of any size as offsets + indices, its sharp features,
//! and the OpenSubdiv tags read with it that g1cc does not apply. Nothing here is validated beyond what `validate_arrays` checks; `Mesh`
//! (in `mod.rs`) is the validated mesh with its half-edge topology.

use serde::Serialize;

use super::error::{MeshError, MeshResult};
use super::features::Features;

/// One OpenSubdiv tag line `t name nint/nfloat/nstring ints… floats… strings…` that g1cc does not
/// apply (the ones it applies become [`Features`]), kept so that a build can name it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Tag {
    /// The tag's name (`crease`, `corner`, …).
    pub name: String,
    /// Its integer arguments.
    pub ints: Vec<i64>,
    /// Its float arguments.
    pub floats: Vec<f64>,
    /// Its string arguments.
    pub strings: Vec<String>,
}

/// Positions (V×3), faces as `face_vertices[face_offsets[f]..face_offsets[f + 1]]`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PolygonMesh {
    /// Vertex positions.
    pub positions: Vec<[f64; 3]>,
    /// Where each face starts in `face_vertices`, and its end (F + 1 entries, from 0).
    pub face_offsets: Vec<u32>,
    /// The faces' vertices, face after face, counter-clockwise seen from outside.
    pub face_vertices: Vec<u32>,
    /// Creases, corners, holes and the boundary rule.
    pub features: Features,
    /// Tag lines read and not applied.
    pub tags: Vec<Tag>,
    /// The vertex each vertex after the input's copies, where pinch vertices were split
    /// ([`super::pinches::split_pinch_vertices`]); empty otherwise.
    pub pinch_copies: Vec<u32>,
}

impl PolygonMesh {
    /// A mesh from flat arrays. `face_offsets` has one entry per face plus a final one.
    pub fn new(positions: Vec<[f64; 3]>, face_offsets: Vec<u32>, face_vertices: Vec<u32>) -> MeshResult<Self> {
        if face_offsets.first() != Some(&0)
            || face_offsets.windows(2).any(|w| w[1] < w[0])
            || *face_offsets.last().unwrap() as usize != face_vertices.len()
        {
            return Err(MeshError::BadFaceOffsets);
        }
        Ok(Self { positions, face_offsets, face_vertices, ..Default::default() })
    }

    /// A mesh from one index list per face.
    pub fn from_faces<F: AsRef<[u32]>>(positions: Vec<[f64; 3]>, faces: &[F]) -> Self {
        let mut face_offsets = Vec::with_capacity(faces.len() + 1);
        let mut face_vertices = Vec::new();
        face_offsets.push(0);
        for face in faces {
            face_vertices.extend_from_slice(face.as_ref());
            face_offsets.push(face_vertices.len() as u32);
        }
        Self { positions, face_offsets, face_vertices, ..Default::default() }
    }

    /// Vertices, used by a face or not.
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// Faces.
    pub fn face_count(&self) -> usize {
        self.face_offsets.len() - 1
    }

    /// The vertices of face `f`, in order.
    pub fn face(&self, f: usize) -> &[u32] {
        &self.face_vertices[self.face_offsets[f] as usize..self.face_offsets[f + 1] as usize]
    }

    /// Every face's vertices, in face order.
    pub fn faces(&self) -> impl ExactSizeIterator<Item = &[u32]> + '_ {
        self.face_offsets.windows(2).map(move |w| &self.face_vertices[w[0] as usize..w[1] as usize])
    }

    /// Whether every face has four vertices.
    pub fn is_all_quads(&self) -> bool {
        self.face_offsets.windows(2).all(|w| w[1] - w[0] == 4)
    }

    /// The checks that need no topology: at least one face, indices in range, at least three
    /// distinct vertices and no repeated vertex per face, finite coordinates.
    ///
    /// Each check first runs over the whole array in a form the compiler vectorizes, and only
    /// when it fails looks for the first offender to name.
    pub fn validate_arrays(&self) -> MeshResult<()> {
        if self.face_count() == 0 {
            return Err(MeshError::NoFaces);
        }
        let vertex_count = self.vertex_count();
        if self.face_vertices.iter().fold(0, |max, &v| max.max(v)) as usize >= vertex_count {
            let (face, index) = self
                .faces()
                .enumerate()
                .find_map(|(f, face)| face.iter().find(|&&v| v as usize >= vertex_count).map(|&v| (f, v)))
                .unwrap();
            return Err(MeshError::IndexOutOfRange { face, index: index as i64, vertex_count });
        }
        if !self.faces_have_distinct_vertices() {
            for (f, face) in self.faces().enumerate() {
                check_face_vertices(f, face)?;
            }
        }
        // Exponent bits all set: infinite or NaN.
        const EXPONENT: u64 = 0x7ff0_0000_0000_0000;
        if self.positions.as_flattened().iter().fold(false, |bad, c| bad | (c.to_bits() & EXPONENT == EXPONENT)) {
            let (vertex, value) = self
                .positions
                .iter()
                .enumerate()
                .find_map(|(v, p)| p.iter().find(|c| !c.is_finite()).map(|&c| (v, c)))
                .unwrap();
            return Err(MeshError::NonFiniteVertex { vertex, value });
        }
        Ok(())
    }

    /// Whether no face repeats a vertex, decided without branching for triangles and quads
    /// (the faces of almost every mesh); a mesh with other faces is checked face by face.
    fn faces_have_distinct_vertices(&self) -> bool {
        let size = self.face_offsets[1] - self.face_offsets[0];
        if !self.face_offsets.windows(2).all(|w| w[1] - w[0] == size) {
            return false;
        }
        match size {
            3 => self.face_vertices.chunks_exact(3).fold(true, |ok, f| ok & (f[0] != f[1]) & (f[1] != f[2]) & (f[0] != f[2])),
            4 => self.face_vertices.chunks_exact(4).fold(true, |ok, f| {
                ok & (f[0] != f[1]) & (f[0] != f[2]) & (f[0] != f[3]) & (f[1] != f[2]) & (f[1] != f[3]) & (f[2] != f[3])
            }),
            _ => false,
        }
    }
}

fn check_face_vertices(face: usize, vertices: &[u32]) -> MeshResult<()> {
    // Counted without allocating for the usual small faces: a million faces would otherwise
    // cost a million allocations.
    let distinct = match vertices.len() {
        0..=8 => (0..vertices.len()).filter(|&i| !vertices[..i].contains(&vertices[i])).count(),
        _ => {
            let mut sorted = vertices.to_vec();
            sorted.sort_unstable();
            sorted.dedup();
            sorted.len()
        }
    };
    if distinct < 3 {
        return Err(MeshError::DegenerateFace {
            face,
            reason: format!("it has {distinct} distinct vertices {vertices:?}; a face needs at least 3"),
        });
    }
    if distinct != vertices.len() {
        let repeated = vertices.iter().find(|v| vertices.iter().filter(|w| w == v).count() > 1).unwrap();
        return Err(MeshError::DegenerateFace { face, reason: format!("it lists vertex {repeated} twice in {vertices:?} (0-based ids)") });
    }
    Ok(())
}

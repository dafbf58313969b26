//! A built surface: the mesh it was built on (after preparation, and cut along its creases),
//! its smoothing operator S, its Bézier patches (patch k on face k of that mesh) and their
//! adjacency. `update` follows a moving cage by moving the mesh's vertices, without touching any
//! topology: the nets are `S · V` of the new vertices when next evaluated.

use std::sync::{Arc, OnceLock};

use super::adjacency::PatchAdjacency;
use super::bezier::BezierPatches;
use crate::mesh::precondition::{self, PreconditionReport};
use crate::mesh::{Mesh, MeshError, MeshResult, VertexId};
pub use crate::schemes::Scheme;
use crate::stencils::{assemble_acc3, assemble_g1, two_face_corner_fans, SmoothingOperator};
use crate::subdivision::{
    patch_mesh, prepare_for, refine, refine_positions, BoundaryInterpolation, PrepareReport, DEFAULT_CREASE_STEPS,
};


/// How to build a [`Surface`] from a cage.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BuildOptions {
    /// Default: the paper's G1 scheme with the CS-S strategy.
    pub scheme: Scheme,
    /// Refine the mesh until the scheme can use it (ACC3: one step makes a polygon mesh all
    /// quads; G1: `subdivision::prepare`; both: steps that resolve semi-sharp creases, up to
    /// `crease_steps`); otherwise such a mesh is an error naming the faces.
    pub prepare: bool,
    /// The most preparation steps spent on semi-sharp creases (default
    /// `subdivision::DEFAULT_CREASE_STEPS`, at most `subdivision::MAX_CREASE_STEPS`, which
    /// leaves none semi-sharp); creases still semi-sharp after them are made infinitely sharp.
    pub crease_steps: usize,
    /// Corner rule of the Catmull–Clark steps of preparation and of the patches.
    pub boundary: BoundaryInterpolation,
    /// G1 only: elevate the ACC3 patches so that every patch has degree 5.
    pub uniform_quintic: bool,
    /// G1 only: refuse an interior vertex of valence 2 (a `MeshError` naming it) instead of
    /// giving its faces ACC3 patches ([`Surface::valence_two_fallback`]).
    pub strict: bool,
}

impl Default for BuildOptions {
    fn default() -> Self {
        Self {
            scheme: Scheme::G1(crate::schemes::g1::Strategy::CS_S),
            prepare: true,
            crease_steps: DEFAULT_CREASE_STEPS,
            boundary: BoundaryInterpolation::EdgeOnly,
            uniform_quintic: false,
            strict: false,
        }
    }
}

/// A built surface: one Bézier patch per face of [`Surface::mesh`], factored over the
/// smoothing operator S, with the cage and the preparation that led to it (`docs/architecture.md`).
#[derive(Clone, Debug)]
pub struct Surface {
    /// The mesh as given (the cage `update` takes positions for).
    cage: Mesh,
    options: BuildOptions,
    preparation: PrepareReport,
    /// For a mesh cut along its creases (or with holes): the cage after the preparation steps,
    /// before the cut (otherwise that is `mesh()` itself), its vertex that each vertex of
    /// `mesh()` copies, and its face that each face of `mesh()` is.
    uncut: Option<(Mesh, Vec<u32>, Vec<u32>)>,
    /// The patches, factored over S and the mesh they are built on.
    patches: BezierPatches,
    /// Made when first asked for: evaluation never needs it, analysis and export do.
    adjacency: OnceLock<PatchAdjacency>,
}

/// Refuses a face of more vertices, or a vertex of more faces, than `scheme` builds patches
/// for ([`Scheme::max_faces_around_a_vertex`], [`Scheme::max_faces_around_a_boundary_vertex`]
/// for a vertex on the boundary, on a sharp edge or next to a hole), naming the first.
/// Refinement keeps a vertex's faces and turns a face of N vertices into a vertex of N faces,
/// so the cage tells. Only the irregular vertices and, in a mesh with other faces than quads,
/// the faces are looked at.
fn check_ring_sizes(cage: &Mesh, scheme: Scheme) -> MeshResult<()> {
    // (how many, where, the scheme's limit there, ACC3's limit there)
    let reason = |what: String, at: &str, limit: usize, acc3_limit: usize| {
        let other = if scheme == Scheme::Acc3 { String::new() } else { format!("; scheme 'acc3' takes up to {acc3_limit}") };
        format!(
            "{what}: the {} scheme builds patches around at most {limit} faces at {at} (every patch there depends on the \
             whole ring, so the time of their nets grows with the square){other}; split it in the modeller",
            scheme.name()
        )
    };
    let (limit, acc3_limit) = (scheme.max_faces_around_a_vertex(), Scheme::Acc3.max_faces_around_a_vertex());
    if !cage.is_all_quads() {
        let polygons = cage.polygons();
        if let Some(face) = (0..cage.face_count()).find(|&f| polygons.face(f).len() > limit) {
            let what = format!("{} vertices, once refined a vertex of as many faces", polygons.face(face).len());
            return Err(MeshError::UnsupportedFace { face, reason: reason(what, "a vertex", limit, acc3_limit) });
        }
    }
    let (topology, sharpness) = (cage.topology(), cage.sharpness());
    let (fan_limit, acc3_fan_limit) = (scheme.max_faces_around_a_boundary_vertex(), Scheme::Acc3.max_faces_around_a_boundary_vertex());
    for (v, _) in cage.regular_flags().iter().enumerate().filter(|(_, &regular)| !regular) {
        let v = VertexId(v as u32);
        let faces = topology.face_valence(v);
        if faces <= fan_limit {
            continue;
        }
        let fan = topology.is_boundary_vertex(v)
            || topology.outgoing(v).any(|h| sharpness.halfedge(h) > 0.0 || sharpness.is_hole(topology.face(h)));
        let what = format!("{faces} faces around it");
        let reason = if fan {
            reason(what, "a vertex on the boundary, a crease or a hole", fan_limit, acc3_fan_limit)
        } else if faces > limit {
            reason(what, "a vertex", limit, acc3_limit)
        } else {
            continue;
        };
        return Err(MeshError::UnsupportedVertex { vertex: v.index(), reason });
    }
    Ok(())
}

impl Surface {
    /// Builds the surface of `cage`: prepares it (unless `options.prepare` is false, when a mesh
    /// the scheme cannot use is an error naming the faces), cuts it along its creases, assembles S
    /// and factors the patches over it. Errors name the face or vertex at fault.
    pub fn build(cage: &Mesh, options: BuildOptions) -> MeshResult<Self> {
        check_ring_sizes(cage, options.scheme)?;
        let mut prepared = cage.clone();
        let mut preparation = PrepareReport::default();
        if options.prepare {
            (prepared, preparation) = match options.scheme {
                Scheme::G1(_) => prepare_for(cage, options.boundary, options.crease_steps, precondition::check)?,
                Scheme::Acc3 => prepare_for(cage, options.boundary, options.crease_steps, |mesh| PreconditionReport {
                    non_quad_faces: mesh.topology().faces().filter(|&f| mesh.topology().face_size(f) != 4).map(|f| f.0).collect(),
                    ..Default::default()
                })?,
            };
        }
        // Without preparation semi-sharp creases are made sharp here, as preparation does once
        // its crease steps are spent.
        let mut made_sharp = preparation.features.semi_sharp_made_sharp;
        if prepared.sharpness().largest_semi_sharpness() > 0.0 {
            let changed;
            (prepared, changed) = prepared.with_semi_sharp_made_infinite();
            made_sharp += changed;
        }
        let (mesh, uncut) = match patch_mesh(&prepared, options.boundary)? {
            Some((cut, features)) => {
                preparation.features = features;
                (cut.mesh, Some((prepared, cut.origin, cut.faces)))
            }
            None => (prepared, None),
        };
        preparation.features.semi_sharp_made_sharp = made_sharp;
        let operator = match options.scheme {
            Scheme::Acc3 => assemble_acc3(&mesh)?,
            Scheme::G1(strategy) => {
                preparation.features.c0_corner_fans = two_face_corner_fans(&mesh).1.len();
                assemble_g1(&mesh, strategy, options.uniform_quintic, options.strict)?
            }
        };
        let patches = BezierPatches::factored(Arc::new(operator));
        Ok(Self { cage: cage.clone(), options, preparation, uncut, patches, adjacency: OnceLock::new() })
    }

    /// Follows moved vertices: `positions` are those of the cage (refined again through the
    /// preparation steps), or, when the counts differ, of the prepared mesh or of `mesh()`.
    pub fn update(&mut self, positions: &[[f64; 3]]) -> MeshResult<()> {
        if let Some((vertex, value)) =
            positions.iter().enumerate().find_map(|(v, p)| p.iter().find(|x| !x.is_finite()).map(|&x| (v, x)))
        {
            return Err(MeshError::NonFiniteVertex { vertex, value });
        }
        let prepared = if positions.len() == self.cage.vertex_count() {
            let mut current = positions.to_vec();
            let mut level = self.cage.clone();
            for step in 0..self.preparation.steps {
                current = refine_positions(&level, &current, self.options.boundary);
                if step + 1 < self.preparation.steps {
                    level = refine(&level, self.options.boundary)?;
                }
            }
            current
        } else if positions.len() == self.prepared().vertex_count() || positions.len() == self.mesh().vertex_count() {
            positions.to_vec()
        } else {
            return Err(MeshError::WrongCount {
                what: format!("cage positions (or {} of the prepared mesh)", self.prepared().vertex_count()),
                expected: self.cage.vertex_count(),
                got: positions.len(),
            });
        };
        let cut_count = self.mesh().vertex_count();
        let Some((uncut, origin, _)) = &mut self.uncut else { return self.patches.move_vertices(prepared) };
        let moved: Vec<[f64; 3]> =
            if prepared.len() == cut_count { prepared } else { origin.iter().map(|&v| prepared[v as usize]).collect() };
        // Vertex v of the prepared mesh is vertex v of the cut one (its first copy).
        uncut.set_positions(moved[..uncut.vertex_count()].to_vec())?;
        self.patches.move_vertices(moved)
    }

    /// The interior vertices of valence 2 of [`Surface::mesh`] whose faces have ACC3 patches
    /// in a G1 surface (C0 there): the paper's masks need valence 3 or more.
    pub fn valence_two_fallback(&self) -> Vec<VertexId> {
        match self.options.scheme {
            Scheme::G1(_) => crate::stencils::valence_two_vertices(self.mesh()),
            Scheme::Acc3 => Vec::new(),
        }
    }

    /// The cage after the preparation steps, with its creases (before the cut).
    pub fn prepared(&self) -> &Mesh {
        self.uncut.as_ref().map_or_else(|| self.mesh(), |(mesh, _, _)| mesh)
    }

    /// For a surface cut along creases: the vertex of [`Surface::prepared`] each vertex of
    /// [`Surface::mesh`] copies (`None`: the two meshes are the same).
    pub fn vertex_origin(&self) -> Option<&[u32]> {
        self.uncut.as_ref().map(|(_, origin, _)| origin.as_slice())
    }

    /// The mesh the patches are built on: the cage after the preparation steps, cut along its
    /// creases (each side's copy of a crease vertex is a vertex of its own).
    pub fn mesh(&self) -> &Mesh {
        self.operator().mesh()
    }
    /// The mesh as given.
    pub fn cage(&self) -> &Mesh {
        &self.cage
    }
    /// The preparation steps taken and how the sharp features reached the patches.
    pub fn preparation(&self) -> &PrepareReport {
        &self.preparation
    }
    /// The smoothing operator S.
    pub fn operator(&self) -> &SmoothingOperator {
        self.patches.operator().expect("a built surface's patches are factored over S")
    }
    /// The Bézier patches.
    pub fn patches(&self) -> &BezierPatches {
        &self.patches
    }
    /// Which patch is across each side of each patch (found when first asked for).
    pub fn adjacency(&self) -> &PatchAdjacency {
        self.adjacency.get_or_init(|| PatchAdjacency::of_quad_mesh(self.mesh()))
    }
    /// The scheme built with.
    pub fn scheme(&self) -> Scheme {
        self.options.scheme
    }
    /// The corner rule of the preparation steps (and of the limit surface the patches approximate).
    pub fn boundary(&self) -> BoundaryInterpolation {
        self.options.boundary
    }
    /// The patch sides the surface is cut along (its creases, not the mesh's boundary or a
    /// hole's): per side (patch, side, the patch across, its side, whether that side runs the
    /// other way). Sides: 0 (v = 0), 1 (u = 1), 2 (v = 1), 3 (u = 0). Empty without a cut.
    pub fn crease_sides(&self) -> Vec<(u32, u8, u32, u8, bool)> {
        if self.uncut.is_none() {
            return Vec::new();
        }
        let cut = self.adjacency();
        let whole = PatchAdjacency::of_quad_mesh(self.prepared());
        let face_of_patch = self.face_of_patch();
        // Holes make no patches: their faces have none.
        let mut patch_of_face = vec![None; self.prepared().face_count()];
        for (p, &f) in face_of_patch.iter().enumerate() {
            patch_of_face[f as usize] = Some(p as u32);
        }
        let mut sides = Vec::new();
        for (p, &f) in face_of_patch.iter().enumerate() {
            for s in 0..4 {
                let across = whole.neighbor[f as usize][s].and_then(|g| patch_of_face[g as usize]);
                let Some(q) = across.filter(|_| cut.neighbor[p][s].is_none()) else { continue };
                sides.push((p as u32, s as u8, q, whole.neighbor_side[f as usize][s], whole.reversed[f as usize][s]));
            }
        }
        sides
    }
    /// The face of [`Surface::prepared`] each patch lies on: patch k is face k of `mesh()`,
    /// and so of the prepared mesh unless that has holes (which make no patches).
    pub fn face_of_patch(&self) -> Vec<u32> {
        match &self.uncut {
            Some((_, _, faces)) => faces.clone(),
            None => (0..self.patches.patch_count() as u32).collect(),
        }
    }
}

//! Export layer: files written from tessellations (and, later, from the exact patches).
//! Every writer goes through `mesh::io::write_atomically`, so a failure never leaves a
//! truncated file.

pub mod bezierview;
pub mod gismo_xml;
pub mod gltf;
pub mod iges;
pub mod step;
pub mod tessellation_files;
pub mod viewer_data;
pub mod vtk;

//! Element ids: one type per kind of element, so that a face cannot be passed where a vertex is
//! meant. Each wraps the element's index (`#[repr(transparent)]` over `u32`: no cost in memory
//! or time), and a missing element is `None`, never a sentinel.
//!
//! Arrays of elements stay plain `u32` (a face's vertices, a stencil, the patch ids of a query):
//! they are what files and numpy hold, and what the kernels read; the ids type the single
//! elements that navigation takes and returns.

macro_rules! element_id {
    ($(#[$doc:meta])* $name:ident) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash)]
        #[repr(transparent)]
        pub struct $name(pub u32);

        impl $name {
            /// The index into the arrays of its kind.
            #[inline]
            pub const fn index(self) -> usize {
                self.0 as usize
            }

            /// Every id below `count`, in order.
            pub fn all(count: usize) -> impl DoubleEndedIterator<Item = Self> + ExactSizeIterator + Clone {
                (0..count as u32).map(Self)
            }
        }

        impl From<$name> for usize {
            #[inline]
            fn from(id: $name) -> usize {
                id.index()
            }
        }

        impl std::fmt::Display for $name {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                self.0.fmt(f)
            }
        }
    };
}

element_id!(
    /// A vertex: an index into the mesh's positions.
    VertexId
);
element_id!(
    /// A half-edge, which is a face corner: half-edge `h` is entry `h` of the faces' vertex
    /// array and runs from that corner's vertex to the next corner's of the same face.
    HalfEdgeId
);
element_id!(
    /// A face, in the order of the mesh's faces.
    FaceId
);
element_id!(
    /// An undirected edge: edges are numbered in the order of their first half-edge.
    EdgeId
);

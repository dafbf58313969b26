//! STEP (ISO 10303-21; AP214 by default, AP242 on request): every patch an exact
//! `B_SPLINE_SURFACE_WITH_KNOTS` (Bézier knots, its own degree), the faces sewn into one shell:
//! one `VERTEX_POINT` per mesh vertex and one `EDGE_CURVE` per mesh edge, shared by the faces on
//! both sides. A closed mesh gives a `CLOSED_SHELL` in a `MANIFOLD_SOLID_BREP`; an open one an
//! `OPEN_SHELL` in a `SHELL_BASED_SURFACE_MODEL`. Conventions: `docs/formats.md`.

use std::io::Write;
use std::path::Path;

use crate::mesh::io::write_atomically;
use crate::mesh::{MeshError, MeshResult};
use crate::patches::Surface;

/// Which application protocol the header names.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StepSchema {
    /// AP214 (automotive design).
    Ap214,
    /// AP242 (managed model-based 3D engineering).
    Ap242,
}

/// Length unit of the file (the coordinates are written as they are).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LengthUnit {
    /// Millimetres (STEP's usual).
    Millimetre,
    /// Centimetres.
    Centimetre,
    /// Metres.
    Metre,
    /// Inches.
    Inch,
}

impl StepSchema {
    /// "ap214" or "ap242".
    pub fn named(name: &str) -> MeshResult<Self> {
        match name {
            "ap214" => Ok(StepSchema::Ap214),
            "ap242" => Ok(StepSchema::Ap242),
            other => Err(MeshError::BadOption { option: "STEP schema", value: other.into(), accepted: "'ap214' or 'ap242'" }),
        }
    }
}

impl LengthUnit {
    /// "mm", "cm", "m" or "in".
    pub fn named(name: &str) -> MeshResult<Self> {
        match name {
            "mm" => Ok(LengthUnit::Millimetre),
            "cm" => Ok(LengthUnit::Centimetre),
            "m" => Ok(LengthUnit::Metre),
            "in" => Ok(LengthUnit::Inch),
            other => Err(MeshError::BadOption { option: "unit", value: other.into(), accepted: "'mm', 'cm', 'm' or 'in'" }),
        }
    }
}

/// What a STEP file names in its header besides the geometry.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StepOptions {
    /// The application protocol.
    pub schema: StepSchema,
    /// The length unit.
    pub unit: LengthUnit,
}

impl Default for StepOptions {
    fn default() -> Self {
        Self { schema: StepSchema::Ap214, unit: LengthUnit::Millimetre }
    }
}

/// A Part 21 real: always with a decimal point and a capital E (`1.E0`, `-2.5E-3`), the
/// shortest form that reads back to the same double.
pub fn step_real(x: f64) -> String {
    let text = format!("{x:E}");
    let (mantissa, exponent) = text.split_once('E').unwrap();
    if mantissa.contains('.') { format!("{mantissa}E{exponent}") } else { format!("{mantissa}.E{exponent}") }
}


/// Control points along side `side` of a net of degree `d`, from the side's first corner.
fn side_points(net: &[[f64; 3]], d: usize, side: usize) -> Vec<[f64; 3]> {
    let at = |i: usize, j: usize| net[i * (d + 1) + j];
    match side {
        0 => (0..=d).map(|i| at(i, 0)).collect(),
        1 => (0..=d).map(|j| at(d, j)).collect(),
        2 => (0..=d).rev().map(|i| at(i, d)).collect(),
        _ => (0..=d).rev().map(|j| at(0, j)).collect(),
    }
}

/// The current UTC time as ISO 8601 (`YYYY-MM-DDThh:mm:ss`), for the header.
fn timestamp() -> String {
    let [year, month, day, hour, minute, second] = utc_now();
    format!("{year:04}-{month:02}-{day:02}T{hour:02}:{minute:02}:{second:02}")
}

/// The current UTC time as [year, month, day, hour, minute, second].
pub(crate) fn utc_now() -> [i64; 6] {
    let seconds = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_secs()) as i64;
    let (days, rest) = (seconds.div_euclid(86_400), seconds.rem_euclid(86_400));
    // Civil date from days since 1970-01-01 (H. Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let day_of_era = z - era * 146_097;
    let year_of_era = (day_of_era - day_of_era / 1460 + day_of_era / 36_524 - day_of_era / 146_096) / 365;
    let day_of_year = day_of_era - (365 * year_of_era + year_of_era / 4 - year_of_era / 100);
    let mp = (5 * day_of_year + 2) / 153;
    let day = day_of_year - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = year_of_era + era * 400 + i64::from(month <= 2);
    [year, month, day, rest / 3600, rest / 60 % 60, rest % 60]
}

/// Entity numbering, each entity written to `out` as it is added.
struct Writer<'a> {
    out: &'a mut dyn std::fmt::Write,
    next: usize,
    /// The first formatting (that is, I/O) failure, returned at the end.
    result: std::fmt::Result,
}

impl Writer<'_> {
    fn add(&mut self, entity: &str) -> usize {
        let id = self.next;
        self.next += 1;
        if self.result.is_ok() {
            self.result = writeln!(self.out, "#{id}={entity};");
        }
        id
    }

    fn point(&mut self, p: [f64; 3]) -> usize {
        self.add(&format!("CARTESIAN_POINT('',({},{},{}))", step_real(p[0]), step_real(p[1]), step_real(p[2])))
    }

    /// `(#a,#b,…)`-ready list of new CARTESIAN_POINT entities.
    fn point_list(&mut self, points: &[[f64; 3]]) -> String {
        points.iter().map(|&p| format!("#{}", self.point(p))).collect::<Vec<_>>().join(",")
    }
}

/// Writes the Part 21 text of a surface to `out`, entity by entity: the memory it holds is a
/// few ids per vertex, edge and face, not the text.
pub fn write_step_text(surface: &Surface, name: &str, options: StepOptions, out: &mut dyn std::fmt::Write) -> std::fmt::Result {
    let mesh = surface.mesh();
    let topology = mesh.topology();
    let patches = surface.patches();
    let schema = match options.schema {
        StepSchema::Ap214 => "AUTOMOTIVE_DESIGN { 1 0 10303 214 1 1 1 1 }",
        StepSchema::Ap242 => "AP242_MANAGED_MODEL_BASED_3D_ENGINEERING_MIM_LF { 1 0 10303 442 1 1 4 }",
    };
    write!(
        out,
        "ISO-10303-21;\nHEADER;\nFILE_DESCRIPTION(('g1cc surface: {} Bezier patches'),'2;1');\n\
         FILE_NAME('{name}','{}',(''),(''),'g1cc','g1cc','');\nFILE_SCHEMA(('{schema}'));\nENDSEC;\nDATA;\n",
        patches.patch_count(),
        timestamp(),
    )?;
    let mut w = Writer { out, next: 1, result: Ok(()) };

    // Product and representation contexts.
    let application = w.add("APPLICATION_CONTEXT('core data for automotive mechanical design processes')");
    let (protocol_name, protocol_year) = match options.schema {
        StepSchema::Ap214 => ("automotive_design", 2000),
        StepSchema::Ap242 => ("ap242_managed_model_based_3d_engineering", 2014),
    };
    w.add(&format!("APPLICATION_PROTOCOL_DEFINITION('international standard','{protocol_name}',{protocol_year},#{application})"));
    let product_context = w.add(&format!("PRODUCT_CONTEXT('',#{application},'mechanical')"));
    let product = w.add(&format!("PRODUCT('{name}','{name}','g1cc G1 surface',(#{product_context}))"));
    let formation = w.add(&format!("PRODUCT_DEFINITION_FORMATION('','',#{product})"));
    let definition_context = w.add(&format!("PRODUCT_DEFINITION_CONTEXT('part definition',#{application},'design')"));
    let definition = w.add(&format!("PRODUCT_DEFINITION('design','',#{formation},#{definition_context})"));
    let definition_shape = w.add(&format!("PRODUCT_DEFINITION_SHAPE('','',#{definition})"));
    let length_unit = match options.unit {
        LengthUnit::Millimetre => w.add("(LENGTH_UNIT()NAMED_UNIT(*)SI_UNIT(.MILLI.,.METRE.))"),
        LengthUnit::Centimetre => w.add("(LENGTH_UNIT()NAMED_UNIT(*)SI_UNIT(.CENTI.,.METRE.))"),
        LengthUnit::Metre => w.add("(LENGTH_UNIT()NAMED_UNIT(*)SI_UNIT($,.METRE.))"),
        LengthUnit::Inch => {
            let mm = w.add("(LENGTH_UNIT()NAMED_UNIT(*)SI_UNIT(.MILLI.,.METRE.))");
            let factor = w.add(&format!("LENGTH_MEASURE_WITH_UNIT(LENGTH_MEASURE(2.54E1),#{mm})"));
            let dimensions = w.add("DIMENSIONAL_EXPONENTS(1.E0,0.E0,0.E0,0.E0,0.E0,0.E0,0.E0)");
            w.add(&format!("(CONVERSION_BASED_UNIT('INCH',#{factor})LENGTH_UNIT()NAMED_UNIT(#{dimensions}))"))
        }
    };
    let angle_unit = w.add("(NAMED_UNIT(*)PLANE_ANGLE_UNIT()SI_UNIT($,.RADIAN.))");
    let solid_angle_unit = w.add("(NAMED_UNIT(*)SI_UNIT($,.STERADIAN.)SOLID_ANGLE_UNIT())");
    let uncertainty = w.add(&format!(
        "UNCERTAINTY_MEASURE_WITH_UNIT(LENGTH_MEASURE(1.E-7),#{length_unit},'distance_accuracy_value','confusion accuracy')"
    ));
    let context = w.add(&format!(
        "(GEOMETRIC_REPRESENTATION_CONTEXT(3)GLOBAL_UNCERTAINTY_ASSIGNED_CONTEXT((#{uncertainty}))\
         GLOBAL_UNIT_ASSIGNED_CONTEXT((#{length_unit},#{angle_unit},#{solid_angle_unit}))REPRESENTATION_CONTEXT('',''))"
    ));
    let origin = w.add("CARTESIAN_POINT('',(0.E0,0.E0,0.E0))");
    let z = w.add("DIRECTION('',(0.E0,0.E0,1.E0))");
    let x = w.add("DIRECTION('',(1.E0,0.E0,0.E0))");
    let placement = w.add(&format!("AXIS2_PLACEMENT_3D('',#{origin},#{z},#{x})"));

    // One vertex per vertex of the prepared mesh, at its patch corner: the copies that cutting
    // along a crease made of a vertex are one vertex of the shell again, and the two sides of a
    // crease share its edge, so that the shell stays sewn there.
    let origin = |v: u32| surface.vertex_origin().map_or(v, |origin| origin[v as usize]);
    let mut vertex_ids = vec![0usize; surface.prepared().vertex_count()];
    for f in topology.faces() {
        let d = patches.degree(f.index());
        let net = patches.net(f.index());
        for (c, &v) in topology.face_vertices(f).iter().enumerate() {
            let v = origin(v);
            if vertex_ids[v as usize] == 0 {
                let corner = [net[0], net[d * (d + 1)], net[d * (d + 1) + d], net[d]][c];
                let point = w.point(corner);
                vertex_ids[v as usize] = w.add(&format!("VERTEX_POINT('',#{point})"));
            }
        }
    }
    // One edge curve per mesh edge, running from origin to destination of its half-edge,
    // drawn from the adjacent patch of the higher degree; a crease's two boundary edges (the same
    // ends in the prepared mesh) share the first one's curve.
    let mut edge_ids = vec![0usize; topology.edge_count()];
    // Per edge, the prepared vertex its curve starts at.
    let mut edge_starts = vec![0u32; topology.edge_count()];
    // Boundary edges of the cut mesh by their prepared ends: (curve, start, how many use it).
    let mut crease_edges: std::collections::HashMap<(u32, u32), (usize, u32, usize)> = std::collections::HashMap::new();
    for e in topology.edges() {
        let h = topology.edge_halfedge(e);
        let (a, b) = (origin(topology.origin(h).0), origin(topology.dest(h).0));
        edge_starts[e.index()] = a;
        if topology.is_boundary_halfedge(h) && surface.vertex_origin().is_some() {
            if let Some((id, start, uses)) = crease_edges.get_mut(&(a.min(b), a.max(b))) {
                edge_ids[e.index()] = *id;
                edge_starts[e.index()] = *start;
                *uses += 1;
                continue;
            }
        }
        let face = topology.face(h).index();
        let side = topology.position_in_face(h);
        let mut d = patches.degree(face);
        let mut points = side_points(patches.net(face), d, side);
        if let Some(t) = topology.twin(h) {
            let other = topology.face(t).index();
            let other_degree = patches.degree(other);
            if other_degree > d {
                let other_side = topology.position_in_face(t);
                points = side_points(patches.net(other), other_degree, other_side);
                points.reverse();
                d = other_degree;
            }
        }
        let list = w.point_list(&points);
        let curve = w.add(&format!(
            "B_SPLINE_CURVE_WITH_KNOTS('',{d},({list}),.UNSPECIFIED.,.F.,.F.,({},{}),(0.E0,1.E0),.UNSPECIFIED.)",
            d + 1,
            d + 1
        ));
        edge_ids[e.index()] = w.add(&format!("EDGE_CURVE('',#{},#{},#{curve},.T.)", vertex_ids[a as usize], vertex_ids[b as usize]));
        if topology.is_boundary_halfedge(h) {
            crease_edges.insert((a.min(b), a.max(b)), (edge_ids[e.index()], a, 1));
        }
    }
    let mut faces = Vec::with_capacity(mesh.face_count());
    for f in topology.faces() {
        let d = patches.degree(f.index());
        let net = patches.net(f.index());
        let rows: Vec<String> = (0..=d).map(|i| format!("({})", w.point_list(&net[i * (d + 1)..(i + 1) * (d + 1)]))).collect();
        let surface_id = w.add(&format!(
            "B_SPLINE_SURFACE_WITH_KNOTS('',{d},{d},({}),.UNSPECIFIED.,.F.,.F.,.F.,({},{}),({},{}),(0.E0,1.E0),(0.E0,1.E0),.UNSPECIFIED.)",
            rows.join(","),
            d + 1,
            d + 1,
            d + 1,
            d + 1
        ));
        let oriented: Vec<String> = topology
            .face_halfedges(f)
            .map(|h| {
                let e = topology.edge(h);
                let forward = edge_starts[e.index()] == origin(topology.origin(h).0);
                format!("#{}", w.add(&format!("ORIENTED_EDGE('',*,*,#{},{})", edge_ids[e.index()], if forward { ".T." } else { ".F." })))
            })
            .collect();
        let lp = w.add(&format!("EDGE_LOOP('',({}))", oriented.join(",")));
        let bound = w.add(&format!("FACE_OUTER_BOUND('',#{lp},.T.)"));
        faces.push(w.add(&format!("ADVANCED_FACE('',(#{bound}),#{surface_id},.T.)")));
    }
    // Closed when every edge has two faces (a crease's two sides sharing one).
    let closed = crease_edges.values().all(|&(_, _, uses)| uses == 2);
    let face_list = faces.iter().map(|f| format!("#{f}")).collect::<Vec<_>>().join(",");
    let representation = if closed {
        let shell = w.add(&format!("CLOSED_SHELL('',({face_list}))"));
        let solid = w.add(&format!("MANIFOLD_SOLID_BREP('{name}',#{shell})"));
        w.add(&format!("ADVANCED_BREP_SHAPE_REPRESENTATION('{name}',(#{placement},#{solid}),#{context})"))
    } else {
        let shell = w.add(&format!("OPEN_SHELL('',({face_list}))"));
        let model = w.add(&format!("SHELL_BASED_SURFACE_MODEL('{name}',(#{shell}))"));
        w.add(&format!("MANIFOLD_SURFACE_SHAPE_REPRESENTATION('{name}',(#{placement},#{model}),#{context})"))
    };
    w.add(&format!("SHAPE_DEFINITION_REPRESENTATION(#{definition_shape},#{representation})"));
    w.result?;
    w.out.write_str("ENDSEC;\nEND-ISO-10303-21;\n")
}

/// Writes the STEP file of a surface, atomically.
pub fn write_step(surface: &Surface, path: &Path, options: StepOptions) -> MeshResult<()> {
    super::ensure_finite_nets(surface.patches(), path)?;

    let name: String = path
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("g1cc")
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() || c == '_' || c == '-' { c } else { '_' })
        .collect();
    write_atomically(path, |out: &mut dyn Write| super::stream_text(out, |text| write_step_text(surface, &name, options, text)))
}

//! Shapes from closed triangle meshes (STL, binary or ASCII, and OBJ): structures and
//! bathymetry as they come from CAD.
//!
//! The signed distance is the distance to the nearest triangle, found with a bounding
//! volume hierarchy, with the sign of the angle-weighted pseudo-normal of the nearest
//! feature (face, edge or vertex) of that triangle (Bærentzen & Aanæs 2005): robust at
//! edges and corners, where the face normal alone gives the wrong sign. The mesh must be
//! closed and consistently oriented (every edge shared by exactly two triangles, which
//! run it in opposite directions) and have no degenerate triangle. A mesh of several
//! closed surfaces is split into them, each with its own hierarchy: their nesting, not
//! their orientation in the file, decides what is solid (a surface inside no other
//! bounds a solid, one inside that a cavity, and so on), and solids that overlap are
//! united, as the scene unites its solids (the smaller signed distance). Two triangles on
//! the same corners run opposite ways (the face two touching bodies share, where an
//! assembly is exported as one mesh) are dropped, which joins the bodies into one.

use crate::scene::geometry::{Aabb, Shape};
use crate::scene::hierarchy::Hierarchy;
use glam::DVec3;
use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;

/// Why a triangle mesh cannot be a shape.
#[derive(Clone, Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MeshError {
    /// The file could not be read.
    #[error("cannot read mesh file {path}: {source}")]
    Read {
        /// The file.
        path: String,
        /// The cause.
        #[source]
        source: Arc<std::io::Error>,
    },
    /// A line of an OBJ file is not a vertex or face the reader understands.
    #[error("OBJ line {line}: {reason}")]
    Parse {
        /// Line number (1 for the first).
        line: usize,
        /// What is wrong.
        reason: String,
    },
    /// The mesh has no triangle, or only pairs of triangles on the same corners run
    /// opposite ways (faces shared by two bodies, which go; see [`TriangleMesh`]).
    #[error("the mesh has no triangle that bounds a solid (none, or only faces run both ways)")]
    Empty,
    /// A triangle refers to a vertex that does not exist.
    #[error("triangle {triangle} refers to vertex {vertex}, of {vertices}")]
    MissingVertex {
        /// The triangle's index.
        triangle: usize,
        /// The vertex index it names.
        vertex: usize,
        /// Vertices in the mesh.
        vertices: usize,
    },
    /// A vertex is not finite.
    #[error("vertex {vertex} is not finite: {position:?}")]
    NonFinite {
        /// The vertex's index.
        vertex: usize,
        /// Its coordinates.
        position: [f64; 3],
    },
    /// A triangle has (next to) no area for its size (at most 10⁻¹² of its longest edge
    /// squared: its corners on one line): its signed distance has no normal.
    #[error("triangle {triangle} is degenerate: area {area} m² (corners {corners:?})")]
    Degenerate {
        /// The triangle's index.
        triangle: usize,
        /// Its area (m²).
        area: f64,
        /// Its corners.
        corners: [[f64; 3]; 3],
    },
    /// An edge belongs to one triangle only: the mesh has a hole there, so it has no
    /// inside.
    #[error(
        "the mesh is not closed: {open} edges have one triangle, the first from {from:?} to {to:?}"
    )]
    Open {
        /// Edges with one triangle.
        open: usize,
        /// The first such edge's ends.
        from: [f64; 3],
        /// Its other end.
        to: [f64; 3],
    },
    /// A closed surface encloses (next to) no volume: at most 10⁻⁹ of the cube of its
    /// box's diagonal (two sheets lying on one another).
    #[error(
        "closed surface {surface} of the mesh encloses no volume ({volume} m³, its box's diagonal {size} m)"
    )]
    NoVolume {
        /// The surface's index (in the order of its first triangle).
        surface: usize,
        /// Its volume (m³).
        volume: f64,
        /// Its box's diagonal (m).
        size: f64,
    },
    /// An edge is run in the same direction by two triangles (their orientations
    /// disagree), or is shared by more than two.
    #[error(
        "the mesh is not a consistently oriented manifold: the edge from {from:?} to {to:?} is run the same way by {count} triangles (a triangle turned the wrong way, or two bodies that share the edge: give each body its own mesh)"
    )]
    NotManifold {
        /// The edge's ends.
        from: [f64; 3],
        /// Its other end.
        to: [f64; 3],
        /// Triangles that run it the same way.
        count: usize,
    },
    /// A terrain's bottom is not below one of its vertices ([`TriangleMesh::terrain`]).
    #[error("the terrain's bottom {bottom} m is not below vertex {vertex} at {height} m")]
    TerrainBottom {
        /// The vertex's index.
        vertex: usize,
        /// Its height z (m).
        height: f64,
        /// The bottom asked for (m).
        bottom: f64,
    },
    /// A terrain's surface has no outline, or not one closed loop
    /// ([`TriangleMesh::terrain`]).
    #[error("the terrain cannot be closed: {reason}")]
    TerrainOutline {
        /// Loops found (0 where there is none, or where the outline meets itself; 2 for
        /// two or more).
        loops: usize,
        /// What is wrong.
        reason: &'static str,
    },
    /// A grid of heights, or an ESRI ASCII grid file, is not one that can be closed
    /// ([`TriangleMesh::height_grid`], [`TriangleMesh::from_esri_grid`]).
    #[error("the height grid cannot be a terrain: {reason}")]
    TerrainGrid {
        /// What is wrong, and where.
        reason: String,
    },
    /// A terrain's outline, seen from above, is not star-shaped about its centroid: the
    /// bottom's fan would fold at the edge named ([`TriangleMesh::terrain`]).
    #[error(
        "the terrain's outline is not star-shaped about its centroid (seen from above) at the edge from {from:?} to {to:?}: close the mesh yourself and use TriangleMesh::new"
    )]
    TerrainNotStar {
        /// The edge's ends.
        from: [f64; 3],
        /// Its other end.
        to: [f64; 3],
    },
}

/// The feature of a triangle nearest to a point.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
enum Feature {
    #[default]
    Face,
    /// Edge k runs from corner k to corner (k + 1) mod 3.
    Edge(usize),
    Vertex(usize),
}

/// A closed triangle mesh as a [`Shape`] (3D).
///
/// A mesh may hold several closed surfaces (its connected components). Their nesting
/// decides what is solid, whatever way each is oriented in the file: a surface that no
/// other encloses bounds a solid, one inside it a cavity of that solid, one inside the
/// cavity a solid again, and so on; solids that overlap are united. (A CAD export of
/// several bodies often overlaps them, and often turns one inside out.)
///
/// ```
/// use mps::glam::DVec3;
/// use mps::scene::geometry::Shape;
/// use mps::scene::mesh::TriangleMesh;
///
/// // A unit tetrahedron, its triangles counter-clockwise seen from outside.
/// let v = vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z];
/// let tetra = TriangleMesh::new(v, vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])?;
/// assert!(tetra.signed_distance(DVec3::splat(0.1)) < 0.0);
/// assert!((tetra.signed_distance(DVec3::new(-0.5, 0.2, 0.2)) - 0.5).abs() < 1e-12);
/// # Ok::<(), mps::scene::mesh::MeshError>(())
/// ```
#[derive(Clone, Debug)]
pub struct TriangleMesh {
    /// The closed surfaces, each oriented outward (negative signed distance on the side
    /// it encloses).
    surfaces: Vec<Surface>,
    /// The solids: a surface that bounds one, and the surfaces of its cavities.
    solids: Vec<Solid>,
    /// The hierarchy over the solids' boxes (for a mesh of many bodies: a rubble mound's
    /// armour units).
    solid_tree: Hierarchy<DVec3>,
}

/// A solid of a mesh: the inside of surface `outer` less the insides of `cavities`.
#[derive(Clone, Debug)]
struct Solid {
    outer: usize,
    cavities: Vec<usize>,
}

/// One closed, consistently oriented surface (a connected component of a mesh), with
/// its pseudo-normals and its bounding volume hierarchy.
#[derive(Clone, Debug)]
struct Surface {
    vertices: Vec<DVec3>,
    triangles: Vec<[u32; 3]>,
    /// Unit face normals, outward.
    face_normals: Vec<DVec3>,
    /// Per triangle, the pseudo-normal of each edge (the sum of its two faces' normals).
    edge_normals: Vec<[DVec3; 3]>,
    /// Angle-weighted pseudo-normal of each vertex.
    vertex_normals: Vec<DVec3>,
    hierarchy: Hierarchy<DVec3>,
    /// The enclosed volume (m³, positive).
    volume: f64,
}

impl TriangleMesh {
    /// A mesh from its vertices and triangles (corner indices; each closed surface
    /// consistently oriented, either way: see [`TriangleMesh`] for what is solid).
    ///
    /// # Errors
    ///
    /// A [`MeshError`] naming the problem: no triangle, a missing or non-finite vertex, a
    /// degenerate triangle, an open edge, or an edge run the same way twice.
    pub fn new(vertices: Vec<DVec3>, mut triangles: Vec<[u32; 3]>) -> Result<Self, MeshError> {
        if triangles.is_empty() {
            return Err(MeshError::Empty);
        }
        check_corners(&vertices, &triangles)?;
        let corner = |t: &[u32; 3], k: usize| vertices[t[k] as usize];
        // Next to no area for its size: its corners on one line (or one point), whatever
        // the size of the rest of the mesh.
        for (triangle, t) in triangles.iter().enumerate() {
            let (a, b, c) = (corner(t, 0), corner(t, 1), corner(t, 2));
            let area = 0.5 * (b - a).cross(c - a).length();
            let longest = (b - a)
                .length_squared()
                .max((c - b).length_squared())
                .max((a - c).length_squared());
            if area.is_nan() || area <= 1e-12 * longest {
                return Err(MeshError::Degenerate {
                    triangle,
                    area,
                    corners: [a.to_array(), b.to_array(), c.to_array()],
                });
            }
        }
        // Two triangles on the same three corners, run opposite ways, are the face that
        // two touching bodies share (an assembly exported as one mesh): it lies inside
        // their union, so both go, and the two surfaces become one.
        let turned_to_least = |t: &[u32; 3]| {
            let k = (0..3).min_by_key(|&k| t[k]).unwrap_or(0);
            [t[k], t[(k + 1) % 3], t[(k + 2) % 3]]
        };
        let mut on_corners: HashMap<[u32; 3], Vec<usize>> = HashMap::new();
        for (i, t) in triangles.iter().enumerate() {
            let mut key = *t;
            key.sort_unstable();
            on_corners.entry(key).or_default().push(i);
        }
        let mut shared = vec![false; triangles.len()];
        for pair in on_corners.values() {
            if let [i, j] = pair[..]
                && turned_to_least(&triangles[i]) != turned_to_least(&triangles[j])
            {
                shared[i] = true;
                shared[j] = true;
            }
        }
        if shared.iter().any(|&s| s) {
            let mut k = 0;
            triangles.retain(|_| {
                k += 1;
                !shared[k - 1]
            });
            if triangles.is_empty() {
                return Err(MeshError::Empty);
            }
        }
        // Closed and consistently oriented: each directed edge once, its reverse once.
        let mut directed: HashMap<(u32, u32), usize> = HashMap::new();
        for (i, t) in triangles.iter().enumerate() {
            for k in 0..3 {
                let e = directed.entry((t[k], t[(k + 1) % 3]));
                match e {
                    std::collections::hash_map::Entry::Occupied(_) => {
                        let (a, b) = (t[k], t[(k + 1) % 3]);
                        let count = triangles
                            .iter()
                            .filter(|s| (0..3).any(|m| (s[m], s[(m + 1) % 3]) == (a, b)))
                            .count();
                        let at = |v: u32| vertices[v as usize].to_array();
                        return Err(MeshError::NotManifold {
                            from: at(a),
                            to: at(b),
                            count,
                        });
                    }
                    std::collections::hash_map::Entry::Vacant(slot) => {
                        slot.insert(i);
                    }
                }
            }
        }
        let at = |v: u32| vertices[v as usize].to_array();
        let mut open: Vec<(u32, u32)> = directed
            .keys()
            .filter(|(a, b)| !directed.contains_key(&(*b, *a)))
            .copied()
            .collect();
        if !open.is_empty() {
            open.sort_unstable();
            let (a, b) = open[0];
            return Err(MeshError::Open {
                open: open.len(),
                from: at(a),
                to: at(b),
            });
        }
        // Connected components: triangles joined across their edges.
        let mut root: Vec<usize> = (0..triangles.len()).collect();
        fn find(root: &mut [usize], mut i: usize) -> usize {
            while root[i] != i {
                root[i] = root[root[i]];
                i = root[i];
            }
            i
        }
        for (i, t) in triangles.iter().enumerate() {
            for k in 0..3 {
                let j = directed[&(t[(k + 1) % 3], t[k])];
                let (a, b) = (find(&mut root, i), find(&mut root, j));
                root[a.max(b)] = a.min(b);
            }
        }
        let mut component_of = HashMap::new();
        let mut parts: Vec<Vec<[u32; 3]>> = Vec::new();
        for (i, t) in triangles.iter().enumerate() {
            let r = find(&mut root, i);
            let c = *component_of.entry(r).or_insert_with(|| {
                parts.push(Vec::new());
                parts.len() - 1
            });
            parts[c].push(*t);
        }
        let surfaces: Vec<Surface> = parts
            .into_iter()
            .map(|part| Surface::new(&vertices, part))
            .collect();
        // A closed surface flat enough to hold no volume (two sheets on one another) has
        // no inside for the sign to tell.
        for (surface, s) in surfaces.iter().enumerate() {
            let b = s.bounds();
            let size = (b.max - b.min).length();
            if s.volume <= 1e-9 * size * size * size {
                return Err(MeshError::NoVolume {
                    surface,
                    volume: s.volume,
                    size,
                });
            }
        }
        let solids = Self::nest(&surfaces);
        let boxes: Vec<Aabb<DVec3>> = solids.iter().map(|s| surfaces[s.outer].bounds()).collect();
        let centroids: Vec<DVec3> = boxes.iter().map(|b| 0.5 * (b.min + b.max)).collect();
        let solid_tree = Hierarchy::new(&boxes, &centroids);
        Ok(Self {
            surfaces,
            solids,
            solid_tree,
        })
    }

    /// The solids that the surfaces' nesting makes: a surface enclosed by no other (every
    /// vertex strictly inside, and a larger volume) bounds a solid; one whose smallest
    /// encloser bounds a solid is a cavity of it; one whose smallest encloser is a cavity
    /// bounds a solid again.
    fn nest(surfaces: &[Surface]) -> Vec<Solid> {
        let n = surfaces.len();
        let boxes: Vec<Aabb<DVec3>> = surfaces.iter().map(Surface::bounds).collect();
        let encloses = |d: usize, c: usize| {
            d != c
                && surfaces[d].volume > surfaces[c].volume
                && boxes[d].min.cmple(boxes[c].min).all()
                && boxes[c].max.cmple(boxes[d].max).all()
                && surfaces[c]
                    .vertices
                    .iter()
                    .all(|&v| surfaces[d].signed_distance(v) < 0.0)
        };
        // The smallest encloser of each surface, if any.
        let parent: Vec<Option<usize>> = (0..n)
            .map(|c| {
                (0..n)
                    .filter(|&d| encloses(d, c))
                    .min_by(|&a, &b| surfaces[a].volume.total_cmp(&surfaces[b].volume))
            })
            .collect();
        // Down the nesting (an encloser is larger, so it comes first by volume): a
        // surface bounds a solid unless its smallest encloser does.
        let mut by_volume: Vec<usize> = (0..n).collect();
        by_volume.sort_by(|&a, &b| surfaces[b].volume.total_cmp(&surfaces[a].volume));
        let mut solids: Vec<Solid> = Vec::new();
        let mut solid_of: Vec<Option<usize>> = vec![None; n];
        for c in by_volume {
            match parent[c].and_then(|p| solid_of[p]) {
                Some(solid) => solids[solid].cavities.push(c),
                None => {
                    solid_of[c] = Some(solids.len());
                    solids.push(Solid {
                        outer: c,
                        cavities: Vec::new(),
                    });
                }
            }
        }
        solids
    }

    /// A mesh from an STL file, binary or ASCII (vertices with identical coordinates are
    /// merged, as STL repeats them per facet). The format is read from the content, not
    /// from the first word: a binary file whose header begins with `solid`, as many CAD
    /// tools write it, reads as binary; an ASCII file may hold several solids (the parts
    /// of an assembly, all read), a nameless `solid`, white space before it, Windows line
    /// ends and upper-case keywords.
    ///
    /// # Errors
    ///
    /// [`MeshError::Read`] when the file cannot be read or is not STL, else as
    /// [`TriangleMesh::new`].
    pub fn from_stl(path: impl AsRef<Path>) -> Result<Self, MeshError> {
        let (vertices, triangles) = read_stl(path)?;
        Self::new(vertices, triangles)
    }

    /// A mesh from an OBJ file: its `v x y z` vertices and `f` faces (polygons are split
    /// into fans; `v/vt/vn` corners and negative indices are accepted; other lines, `#`
    /// comments and a UTF-8 byte-order mark are ignored). Vertices with identical
    /// coordinates are one corner, as in [`TriangleMesh::from_stl`], so that a file of
    /// separate triangles (a "triangle soup", as converters from STL write) reads as the
    /// closed surface it is.
    ///
    /// # Errors
    ///
    /// [`MeshError::Read`] when the file cannot be read, [`MeshError::Parse`] for a line
    /// it cannot read, else as [`TriangleMesh::new`].
    pub fn from_obj(path: impl AsRef<Path>) -> Result<Self, MeshError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| MeshError::Read {
            path: path.display().to_string(),
            source: Arc::new(e),
        })?;
        Self::from_obj_str(&text)
    }

    /// A mesh from the text of an OBJ file (see [`TriangleMesh::from_obj`]).
    ///
    /// # Errors
    ///
    /// [`MeshError::Parse`] for a line it cannot read, else as [`TriangleMesh::new`].
    pub fn from_obj_str(text: &str) -> Result<Self, MeshError> {
        let (vertices, triangles) = parse_obj(text)?;
        Self::new(vertices, triangles)
    }

    /// The mesh's triangles.
    pub fn triangle_count(&self) -> usize {
        self.surfaces.iter().map(|s| s.triangles.len()).sum()
    }

    /// The closed surfaces (connected components) of the mesh.
    pub fn surface_count(&self) -> usize {
        self.surfaces.len()
    }

    /// The solid volume (m³): each solid's volume less its cavities'; where solids
    /// overlap, the overlap counts once per solid.
    pub fn volume(&self) -> f64 {
        self.solids
            .iter()
            .map(|s| {
                self.surfaces[s.outer].volume
                    - s.cavities
                        .iter()
                        .map(|&c| self.surfaces[c].volume)
                        .sum::<f64>()
            })
            .sum()
    }
}

impl Surface {
    /// A surface from the mesh's vertices and one component's triangles (closed and
    /// consistently oriented): its own vertices, turned outward if it encloses a
    /// negative volume.
    fn new(all: &[DVec3], mut triangles: Vec<[u32; 3]>) -> Self {
        let mut local: HashMap<u32, u32> = HashMap::new();
        let mut vertices = Vec::new();
        for t in &mut triangles {
            for v in t.iter_mut() {
                *v = *local.entry(*v).or_insert_with(|| {
                    vertices.push(all[*v as usize]);
                    (vertices.len() - 1) as u32
                });
            }
        }
        let corner = |t: &[u32; 3], k: usize| vertices[t[k] as usize];
        // Outward: the signed volume Σ a · (b × c) / 6 is positive.
        let signed: f64 = triangles
            .iter()
            .map(|t| corner(t, 0).dot(corner(t, 1).cross(corner(t, 2))))
            .sum::<f64>()
            / 6.0;
        if signed < 0.0 {
            for t in &mut triangles {
                t.swap(1, 2);
            }
        }
        let corner = |t: &[u32; 3], k: usize| vertices[t[k] as usize];
        let face_normals: Vec<DVec3> = triangles
            .iter()
            .map(|t| {
                (corner(t, 1) - corner(t, 0))
                    .cross(corner(t, 2) - corner(t, 0))
                    .normalize()
            })
            .collect();
        let mut edge_sum: HashMap<(u32, u32), DVec3> = HashMap::new();
        let mut vertex_normals = vec![DVec3::ZERO; vertices.len()];
        for (t, n) in triangles.iter().zip(&face_normals) {
            for k in 0..3 {
                let (a, b) = (t[k].min(t[(k + 1) % 3]), t[k].max(t[(k + 1) % 3]));
                *edge_sum.entry((a, b)).or_default() += *n;
                let p = corner(t, k);
                let e1 = (corner(t, (k + 1) % 3) - p).normalize();
                let e2 = (corner(t, (k + 2) % 3) - p).normalize();
                vertex_normals[t[k] as usize] += *n * e1.dot(e2).clamp(-1.0, 1.0).acos();
            }
        }
        let edge_normals = triangles
            .iter()
            .map(|t| {
                std::array::from_fn(|k| {
                    let (a, b) = (t[k].min(t[(k + 1) % 3]), t[k].max(t[(k + 1) % 3]));
                    edge_sum[&(a, b)]
                })
            })
            .collect();
        let boxes: Vec<Aabb<DVec3>> = triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|v| vertices[v as usize]);
                Aabb::new(a.min(b).min(c), a.max(b).max(c))
            })
            .collect();
        let centroids: Vec<DVec3> = triangles
            .iter()
            .map(|t| t.iter().map(|&v| vertices[v as usize]).sum::<DVec3>() / 3.0)
            .collect();
        Self {
            hierarchy: Hierarchy::new(&boxes, &centroids),
            vertices,
            triangles,
            face_normals,
            edge_normals,
            vertex_normals,
            volume: signed.abs(),
        }
    }

    /// The distance to the nearest triangle, negative where the pseudo-normal of its
    /// nearest feature points away from the point (inside the surface).
    fn signed_distance(&self, p: DVec3) -> f64 {
        let (d2, q, t, feature) = self.nearest(p);
        let normal = match feature {
            Feature::Face => self.face_normals[t],
            Feature::Edge(k) => self.edge_normals[t][k],
            Feature::Vertex(k) => self.vertex_normals[self.triangles[t][k] as usize],
        };
        let d = d2.sqrt();
        if (p - q).dot(normal) < 0.0 { -d } else { d }
    }

    /// The box of the surface's vertices.
    fn bounds(&self) -> Aabb<DVec3> {
        self.hierarchy.bounds()
    }

    /// The distance from `p` to the surface's box (0 inside it): a lower bound of the
    /// distance to the surface.
    fn box_distance(&self, p: DVec3) -> f64 {
        self.hierarchy.box_distance(p)
    }

    /// The nearest triangle to `p`: its squared distance, closest point and feature.
    fn nearest(&self, p: DVec3) -> (f64, DVec3, usize, Feature) {
        let (d2, (q, t, feature)) = self.hierarchy.nearest(p, |t| {
            let [a, b, c] = self.triangles[t].map(|v| self.vertices[v as usize]);
            let (q, feature) = closest_on_triangle(p, a, b, c);
            ((p - q).length_squared(), (q, t, feature))
        });
        (d2, q, t, feature)
    }
}

/// Every vertex finite, every triangle's corners among the vertices; else the error
/// naming the first that is not.
pub(crate) fn check_corners(vertices: &[DVec3], triangles: &[[u32; 3]]) -> Result<(), MeshError> {
    if let Some((vertex, p)) = vertices.iter().enumerate().find(|(_, p)| !p.is_finite()) {
        return Err(MeshError::NonFinite {
            vertex,
            position: p.to_array(),
        });
    }
    for (triangle, t) in triangles.iter().enumerate() {
        if let Some(&v) = t.iter().find(|&&v| v as usize >= vertices.len()) {
            return Err(MeshError::MissingVertex {
                triangle,
                vertex: v as usize,
                vertices: vertices.len(),
            });
        }
    }
    Ok(())
}

/// The vertices and triangles of an STL file, binary or ASCII, read as
/// [`TriangleMesh::from_stl`] reads them (vertices with identical coordinates merged),
/// for a mesh that is not closed: a terrain ([`TriangleMesh::terrain`]).
///
/// # Errors
///
/// [`MeshError::Read`] when the file cannot be read or is not STL.
pub fn read_stl(path: impl AsRef<Path>) -> Result<(Vec<DVec3>, Vec<[u32; 3]>), MeshError> {
    let path = path.as_ref();
    let read = |e: std::io::Error| MeshError::Read {
        path: path.display().to_string(),
        source: Arc::new(e),
    };
    let bytes = std::fs::read(path).map_err(read)?;
    let bytes = stl_bytes(bytes)
        .map_err(|reason| read(std::io::Error::new(std::io::ErrorKind::InvalidData, reason)))?;
    let mesh = stl_io::read_stl(&mut std::io::Cursor::new(bytes)).map_err(read)?;
    let vertices = mesh
        .vertices
        .iter()
        .map(|v| DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64))
        .collect();
    let triangles = mesh
        .faces
        .iter()
        .map(|f| f.vertices.map(|v| v as u32))
        .collect();
    Ok((vertices, triangles))
}

/// The vertices and triangles of the text of an OBJ file, read as
/// [`TriangleMesh::from_obj`] reads them (vertices with identical coordinates one
/// corner), for a mesh that is not closed: a terrain ([`TriangleMesh::terrain`]).
///
/// # Errors
///
/// [`MeshError::Parse`] for a line it cannot read.
pub fn parse_obj(text: &str) -> Result<(Vec<DVec3>, Vec<[u32; 3]>), MeshError> {
    let (mut vertices, mut triangles) = (Vec::new(), Vec::new());
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    for (n, line) in text.lines().enumerate() {
        let fail = |reason: String| MeshError::Parse {
            line: n + 1,
            reason,
        };
        let content = line.split('#').next().unwrap_or("");
        let mut words = content.split_whitespace();
        match words.next() {
            Some("v") => {
                let c: Vec<f64> = words
                    .take(3)
                    .map(|w| w.parse().map_err(|_| fail(format!("bad coordinate {w:?}"))))
                    .collect::<Result<_, _>>()?;
                if c.len() < 3 {
                    return Err(fail("a vertex needs three coordinates".into()));
                }
                vertices.push(DVec3::new(c[0], c[1], c[2]));
            }
            Some("f") => {
                let corners: Vec<u32> = words
                    .map(|w| {
                        let first = w.split('/').next().unwrap_or("");
                        let i: i64 = first
                            .parse()
                            .map_err(|_| fail(format!("bad face corner {w:?}")))?;
                        let index = if i < 0 {
                            vertices.len() as i64 + i
                        } else {
                            i - 1
                        };
                        u32::try_from(index)
                            .map_err(|_| fail(format!("face corner {i} out of range")))
                    })
                    .collect::<Result<_, _>>()?;
                if corners.len() < 3 {
                    return Err(fail("a face needs three corners".into()));
                }
                for k in 1..corners.len() - 1 {
                    triangles.push([corners[0], corners[k], corners[k + 1]]);
                }
            }
            _ => {}
        }
    }
    // Each corner to the first vertex at its coordinates (−0 and 0 alike); a corner
    // out of range is left for `new` to report.
    let mut first: HashMap<[u64; 3], u32> = HashMap::new();
    let same: Vec<u32> = vertices
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let key = (*p + DVec3::ZERO).to_array().map(f64::to_bits);
            *first.entry(key).or_insert(i as u32)
        })
        .collect();
    for t in &mut triangles {
        for v in t.iter_mut() {
            if let Some(&s) = same.get(*v as usize) {
                *v = s;
            }
        }
    }
    Ok((vertices, triangles))
}

/// The bytes of an STL file as `stl_io` reads them right, or why they are not STL.
///
/// The format is decided here, not by the first word: a binary STL's 80-byte header is
/// free text, and CAD exporters often begin it with `solid`, which a reader that goes
/// by the first word takes for ASCII. A file is ASCII when it begins with `solid`
/// (after a UTF-8 byte-order mark and white space) and holds no NUL byte (a binary
/// STL's records hold zero bytes, if only in their attribute counts); its facets are
/// then put in one `solid mesh … endsolid mesh` and its keywords made lower case, so
/// that a file of several solids (the parts of an assembly), a nameless `solid`, white
/// space before it and upper-case keywords read as well. Any other file is binary, and
/// must be as long as its triangle count says (84 + 50 n bytes; a count of 0 in a file
/// of whole records, as a writer that streams its triangles leaves it, is read from the
/// length); its header is blanked, so that a header beginning with `solid` is not read
/// as ASCII.
fn stl_bytes(mut bytes: Vec<u8>) -> Result<Vec<u8>, String> {
    let text = bytes
        .strip_prefix(b"\xef\xbb\xbf")
        .unwrap_or(&bytes)
        .trim_ascii_start();
    if text.len() >= 5 && text[..5].eq_ignore_ascii_case(b"solid") && !bytes.contains(&0) {
        // One `solid` around all the facets: a CAD assembly writes a `solid … endsolid`
        // per part, and a reader stops at the first `endsolid`.
        let mut ascii = b"solid mesh\n".to_vec();
        for line in text.split(|&b| b == b'\n') {
            let line = line.to_ascii_lowercase();
            let word = line.trim_ascii_start();
            if !(word.starts_with(b"solid") || word.starts_with(b"endsolid")) {
                ascii.extend_from_slice(&line);
                ascii.push(b'\n');
            }
        }
        ascii.extend_from_slice(b"endsolid mesh\n");
        return Ok(ascii);
    }
    let Some(count) = bytes.get(80..84) else {
        return Err(format!(
            "not an STL file: {} bytes, neither text beginning with `solid` nor a binary STL's 84-byte header",
            bytes.len()
        ));
    };
    let mut triangles = u32::from_le_bytes([count[0], count[1], count[2], count[3]]);
    let records = (bytes.len() as u64).saturating_sub(84);
    if triangles == 0 && records > 0 && records.is_multiple_of(50) {
        // A writer that streamed the triangles left the count at 0: the length tells it.
        triangles = u32::try_from(records / 50).unwrap_or(u32::MAX);
        bytes[80..84].copy_from_slice(&triangles.to_le_bytes());
    }
    let need = 84 + 50 * u64::from(triangles);
    if (bytes.len() as u64) < need {
        return Err(format!(
            "not an STL file, or a truncated one: a binary STL of {} triangles has {need} bytes, this file has {}",
            (need - 84) / 50,
            bytes.len()
        ));
    }
    bytes[..80].fill(b' ');
    Ok(bytes)
}

/// The point of triangle abc nearest to p, and which feature it lies on (Ericson 2005,
/// Real-Time Collision Detection, §5.1.5).
fn closest_on_triangle(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> (DVec3, Feature) {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return (a, Feature::Vertex(0));
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return (b, Feature::Vertex(1));
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return (a + ab * (d1 / (d1 - d3)), Feature::Edge(0));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return (c, Feature::Vertex(2));
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return (a + ac * (d2 / (d2 - d6)), Feature::Edge(2));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (b + (c - b) * w, Feature::Edge(1));
    }
    let denom = 1.0 / (va + vb + vc);
    let (v, w) = (vb * denom, vc * denom);
    (a + ab * v + ac * w, Feature::Face)
}

impl Shape<DVec3> for TriangleMesh {
    /// The signed distance of the union of the mesh's solids, each solid's the larger of
    /// its outer surface's and the negated distances of its cavities' surfaces. Exact
    /// outside; inside, where solids overlap, the depth below the nearest solid's surface.
    fn signed_distance(&self, p: DVec3) -> f64 {
        if let [only] = self.surfaces.as_slice() {
            return only.signed_distance(p);
        }
        self.solid_tree.smallest(p, |s, best| {
            let solid = &self.solids[s];
            let outer = &self.surfaces[solid.outer];
            // Outside its box, a solid is no nearer than the box.
            let below = outer.box_distance(p);
            if below > 0.0 && below >= best {
                return below;
            }
            let mut d = outer.signed_distance(p);
            if d < 0.0 {
                for &c in &solid.cavities {
                    let cavity = &self.surfaces[c];
                    // A cavity farther than the depth cannot be nearer than the outside.
                    if cavity.box_distance(p) < -d {
                        d = d.max(-cavity.signed_distance(p));
                    }
                }
            }
            d
        })
    }

    fn bounds(&self) -> Aabb<DVec3> {
        self.solid_tree.bounds()
    }
}

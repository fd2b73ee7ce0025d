//! The solid below a terrain: an open triangle mesh of a surveyed bed or a beach
//! (bathymetry as survey and GIS tools export it, a surface and not a solid), closed by
//! vertical walls down from its outline and a flat bottom; or below a grid of heights
//! (a digital elevation model, from an ESRI ASCII grid file). The 3D counterpart of
//! [`Polygon::profile`](crate::scene::polygon::Polygon::profile).

use crate::scene::mesh::{MeshError, TriangleMesh, check_corners};
use glam::{DVec2, DVec3};
use std::collections::{HashMap, HashSet};
use std::path::Path;
use std::sync::Arc;

impl TriangleMesh {
    /// The solid between the open surface `vertices`, `triangles` (a terrain: one sheet
    /// whose edge is one closed outline, its triangles consistently oriented either way)
    /// and the plane z = `bottom` below it. The outline is walled vertically down to
    /// the bottom, and the bottom is a fan from the centroid of the outline as seen from
    /// above, so the outline must be star-shaped about that point (a survey's rectangle
    /// or any convex outline is).
    ///
    /// ```
    /// use mps::glam::DVec3;
    /// use mps::scene::geometry::Shape;
    /// use mps::scene::mesh::TriangleMesh;
    ///
    /// // A plane beach rising 1 in 10 along x, 1 m by 0.5 m, two triangles, on a
    /// // bottom 0.1 m below its foot.
    /// let v = vec![
    ///     DVec3::new(0.0, 0.0, 0.0),
    ///     DVec3::new(1.0, 0.0, 0.1),
    ///     DVec3::new(1.0, 0.5, 0.1),
    ///     DVec3::new(0.0, 0.5, 0.0),
    /// ];
    /// let beach = TriangleMesh::terrain(v, vec![[0, 1, 2], [0, 2, 3]], -0.1)?;
    /// assert!((beach.volume() - 0.5 * (0.1 + 0.2) / 2.0).abs() < 1e-12);
    /// assert!(beach.signed_distance(DVec3::new(0.5, 0.25, 0.0)) < 0.0);
    /// assert!(beach.signed_distance(DVec3::new(0.5, 0.25, 0.1)) > 0.0);
    /// # Ok::<(), mps::scene::mesh::MeshError>(())
    /// ```
    ///
    /// # Errors
    ///
    /// [`MeshError::NonFinite`] and [`MeshError::MissingVertex`] as for
    /// [`TriangleMesh::new`]; [`MeshError::TerrainBottom`] for a bottom that is not
    /// below every vertex; [`MeshError::TerrainOutline`] for a surface without an
    /// outline (a closed one), with several (holes, or several sheets), or with a corner
    /// where the outline meets itself; [`MeshError::TerrainNotStar`] for an outline
    /// whose bottom fan would fold; else as [`TriangleMesh::new`] for the closed mesh.
    pub fn terrain(
        mut vertices: Vec<DVec3>,
        mut triangles: Vec<[u32; 3]>,
        bottom: f64,
    ) -> Result<Self, MeshError> {
        check_corners(&vertices, &triangles)?;
        if let Some((vertex, p)) = vertices
            .iter()
            .enumerate()
            .find(|(_, p)| !(bottom.is_finite() && p.z > bottom))
        {
            return Err(MeshError::TerrainBottom {
                vertex,
                height: p.z,
                bottom,
            });
        }
        // Face the sheet up: its area-weighted normal has z > 0.
        let corner = |t: &[u32; 3], k: usize| vertices[t[k] as usize];
        let up: f64 = triangles
            .iter()
            .map(|t| {
                (corner(t, 1) - corner(t, 0))
                    .cross(corner(t, 2) - corner(t, 0))
                    .z
            })
            .sum();
        if up < 0.0 {
            for t in &mut triangles {
                t.swap(1, 2);
            }
        }
        let outline = outline(&triangles)?;
        // The outline's centroid seen from above (its area's), and the fan's check.
        let xy = |v: u32| vertices[v as usize].truncate();
        let mut area = 0.0;
        let mut moment = DVec2::ZERO;
        for (k, &a) in outline.iter().enumerate() {
            let (p, q) = (xy(a), xy(outline[(k + 1) % outline.len()]));
            let cross = p.perp_dot(q);
            area += 0.5 * cross;
            moment += (p + q) * (cross / 6.0);
        }
        let centre = moment / area;
        let size = outline
            .iter()
            .map(|&a| (xy(a) - centre).length_squared())
            .fold(0.0, f64::max);
        for (k, &a) in outline.iter().enumerate() {
            let b = outline[(k + 1) % outline.len()];
            let turn = (xy(a) - centre).perp_dot(xy(b) - centre);
            if !(area > 0.0 && turn > 1e-12 * size) {
                return Err(MeshError::TerrainNotStar {
                    from: vertices[a as usize].to_array(),
                    to: vertices[b as usize].to_array(),
                });
            }
        }
        // Walls: for the outline's edge a → b (as the sheet's triangles run it), the
        // quad b, a, a', b' below it; the bottom: the fan about c' run clockwise seen
        // from above, so that it faces down.
        // The foot of outline vertex k is vertex `first + k`.
        let first = vertices.len() as u32;
        let feet: Vec<DVec3> = outline
            .iter()
            .map(|&a| vertices[a as usize].truncate().extend(bottom))
            .collect();
        vertices.extend(feet);
        let centre_below = vertices.len() as u32;
        vertices.push(centre.extend(bottom));
        let n = outline.len();
        for (k, &a) in outline.iter().enumerate() {
            let b = outline[(k + 1) % n];
            let (a2, b2) = (first + k as u32, first + ((k + 1) % n) as u32);
            triangles.push([b, a, a2]);
            triangles.push([b, a2, b2]);
            triangles.push([centre_below, b2, a2]);
        }
        Self::new(vertices, triangles)
    }

    /// The solid below a grid of heights, closed down to z = `bottom` as
    /// [`TriangleMesh::terrain`] closes a sheet: `heights[j * columns + i]` is the bed's
    /// height z (m) at (x₀ + i Δx, y₀ + j Δy), `origin` = (x₀, y₀), `spacing` = (Δx, Δy);
    /// each cell is two triangles, split along its diagonal from (i, j) to (i + 1, j + 1).
    ///
    /// # Errors
    ///
    /// [`MeshError::TerrainGrid`] for fewer than 2 × 2 heights, a count that is not a
    /// whole number of rows, an origin that is not finite, a spacing that is not finite
    /// and positive, or a height that is not finite (a survey's missing value, named by its column and
    /// row); else as [`TriangleMesh::terrain`].
    pub fn height_grid(
        origin: DVec2,
        spacing: DVec2,
        columns: usize,
        heights: &[f64],
        bottom: f64,
    ) -> Result<Self, MeshError> {
        let grid = |reason: String| MeshError::TerrainGrid { reason };
        if columns < 2 || heights.len() < 2 * columns || !heights.len().is_multiple_of(columns) {
            return Err(grid(format!(
                "{} heights in rows of {columns}: need 2 rows of 2 or more, all full",
                heights.len()
            )));
        }
        if !(origin.is_finite() && spacing.is_finite() && spacing.min_element() > 0.0) {
            return Err(grid(format!(
                "origin {origin} and spacing {spacing}: need finite, and spacing > 0"
            )));
        }
        if let Some(k) = heights.iter().position(|h| !h.is_finite()) {
            return Err(grid(format!(
                "the height at column {}, row {} is {} (a missing value?)",
                k % columns,
                k / columns,
                heights[k]
            )));
        }
        let rows = heights.len() / columns;
        let vertices = heights
            .iter()
            .enumerate()
            .map(|(k, &z)| {
                let (i, j) = ((k % columns) as f64, (k / columns) as f64);
                DVec3::new(origin.x + i * spacing.x, origin.y + j * spacing.y, z)
            })
            .collect();
        let at = |i: usize, j: usize| (j * columns + i) as u32;
        let mut triangles = Vec::with_capacity(2 * (columns - 1) * (rows - 1));
        for j in 0..rows - 1 {
            for i in 0..columns - 1 {
                triangles.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
                triangles.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
            }
        }
        Self::terrain(vertices, triangles, bottom)
    }

    /// [`TriangleMesh::height_grid`] from an ESRI ASCII grid file (`.asc`, as GIS tools
    /// and bathymetry services export a digital elevation model): the header's `ncols`,
    /// `nrows`, `xllcorner` or `xllcenter`, `yllcorner` or `yllcenter`, `cellsize` (or
    /// `dx` and `dy`, for cells that are not square) and the optional `nodata_value`
    /// (any case), then `nrows` rows of `ncols` heights, the northernmost (largest y)
    /// first. The heights sit at the cells' centres.
    ///
    /// # Errors
    ///
    /// [`MeshError::Read`] when the file cannot be read; [`MeshError::TerrainGrid`] for a
    /// header or a height it cannot read, a count of heights that is not `ncols` ×
    /// `nrows`, or a cell that holds the no-data value (named by its row in the file and
    /// its column); else as [`TriangleMesh::height_grid`].
    pub fn from_esri_grid(path: impl AsRef<Path>, bottom: f64) -> Result<Self, MeshError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| MeshError::Read {
            path: path.display().to_string(),
            source: Arc::new(e),
        })?;
        let grid = |reason: String| MeshError::TerrainGrid { reason };
        let text = text.strip_prefix('\u{feff}').unwrap_or(&text);
        let mut header: HashMap<String, f64> = HashMap::new();
        let mut heights = Vec::new();
        for (n, line) in text.lines().enumerate() {
            let mut words = line.split_whitespace().peekable();
            let Some(&first) = words.peek() else { continue };
            if heights.is_empty() && first.parse::<f64>().is_err() {
                let value = words.nth(1).and_then(|w| w.parse::<f64>().ok());
                let Some(value) = value else {
                    return Err(grid(format!("line {}: {line:?} is not `key value`", n + 1)));
                };
                header.insert(first.to_ascii_lowercase(), value);
                continue;
            }
            for w in words {
                let h = w
                    .parse::<f64>()
                    .map_err(|_| grid(format!("line {}: {w:?} is not a height", n + 1)))?;
                heights.push(h);
            }
        }
        let key = |k: &str| {
            header
                .get(k)
                .copied()
                .ok_or_else(|| grid(format!("the header has no `{k}`")))
        };
        let whole = |k: &str| {
            key(k).and_then(|v| {
                (v.fract() == 0.0 && v >= 2.0)
                    .then_some(v as usize)
                    .ok_or_else(|| grid(format!("`{k}` = {v}: need a whole number >= 2")))
            })
        };
        let (columns, rows) = (whole("ncols")?, whole("nrows")?);
        // Square cells of `cellsize`, or `dx` by `dy` (as GDAL writes cells that are not
        // square).
        let cell = match (header.get("dx"), header.get("dy")) {
            (Some(&dx), Some(&dy)) if !header.contains_key("cellsize") => DVec2::new(dx, dy),
            _ => DVec2::splat(key("cellsize")?),
        };
        let corner = |axis: &str, size: f64| match (
            header.get(&format!("{axis}llcorner")),
            header.get(&format!("{axis}llcenter")),
        ) {
            (Some(&c), _) => Ok(c + 0.5 * size),
            (None, Some(&c)) => Ok(c),
            (None, None) => Err(grid(format!(
                "the header has no `{axis}llcorner` or `{axis}llcenter`"
            ))),
        };
        let origin = DVec2::new(corner("x", cell.x)?, corner("y", cell.y)?);
        if heights.len() != columns * rows {
            return Err(grid(format!(
                "{} heights, where ncols × nrows = {columns} × {rows}",
                heights.len()
            )));
        }
        if let Some(nodata) = header.get("nodata_value")
            && let Some(k) = heights.iter().position(|h| h == nodata)
        {
            return Err(grid(format!(
                "row {} of the file (from the top), column {}, holds the no-data value {nodata}: a grid with gaps cannot be closed",
                k / columns + 1,
                k % columns + 1
            )));
        }
        // The file runs from the north; the grid from the south.
        let south_first: Vec<f64> = heights.chunks(columns).rev().flatten().copied().collect();
        Self::height_grid(origin, cell, columns, &south_first, bottom)
    }
}

/// The outline of a sheet of triangles: its edges that one triangle only runs, in the
/// order they join, as one closed loop of vertices (a → next as the triangles run
/// them).
fn outline(triangles: &[[u32; 3]]) -> Result<Vec<u32>, MeshError> {
    let runs: HashSet<(u32, u32)> = triangles
        .iter()
        .flat_map(|t| (0..3).map(move |k| (t[k], t[(k + 1) % 3])))
        .collect();
    let mut next: HashMap<u32, u32> = HashMap::new();
    let mut edges = 0;
    for &(a, b) in runs.iter().filter(|&&(a, b)| !runs.contains(&(b, a))) {
        edges += 1;
        if next.insert(a, b).is_some() {
            return Err(MeshError::TerrainOutline {
                loops: 0,
                reason: "the outline passes through one vertex twice",
            });
        }
    }
    let Some(&start) = next.keys().min() else {
        return Err(MeshError::TerrainOutline {
            loops: 0,
            reason: "the surface has no open edge (it is closed: use TriangleMesh::new)",
        });
    };
    let mut loop_ = vec![start];
    let mut at = next[&start];
    while at != start && loop_.len() <= edges {
        loop_.push(at);
        at = match next.get(&at) {
            Some(&b) => b,
            None => break,
        };
    }
    if at != start || loop_.len() != edges {
        return Err(MeshError::TerrainOutline {
            loops: if loop_.len() < edges { 2 } else { 1 },
            reason: "the outline is not one closed loop (a hole, or several sheets)",
        });
    }
    Ok(loop_)
}

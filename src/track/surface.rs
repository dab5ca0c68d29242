//! The 3D racing surface: the band from the inside rail to the fence
//! triangulated on a `(s, n)` grid, heights from the camber, and a lookup of
//! the triangle under any world point.
//!
//! Height is `z = camber(s)·n` (m above the inside rail, which is taken as
//! level). Each quad of the grid is split into two triangles. The normal of
//! triangle `(p1, p2, p3)` is `N = U × V` with `U = p2 − p1`, `V = p3 − p1`
//! (paper eqs. 11–13), oriented upward; the banking angle is the normal's
//! tilt from vertical, `θ = acos(N_z / |N|)` (rad). The grid steps are chosen
//! so that every edge, the diagonal included, is at most the requested
//! length in 3D.

use super::camber::CamberProfile;
use super::line::{RunningLine, TrackCoord};
use glam::{DVec2, DVec3};

/// Most triangles a surface may have: ~100 bytes each with its share of
/// the vertices, its normal, bank angle and barycentric coordinates, so
/// ~250 MB. The default track has 14,240; a 600 m lap 20 m wide at the
/// smallest edge, 0.2 m, about 1.7 million. Scenarios past it are refused
/// before the surface is built ([`surface_triangles`]).
pub const MAX_SURFACE_TRIANGLES: f64 = 2_500_000.0;

/// The grid of a surface `width` m wide with edges of at most `max_edge`
/// m, the running line `offset` m from the rail and curving at most
/// `kappa_max` 1/m: lanes across, their width dn (m) and the largest step
/// along the running line (m).
fn grid_steps(width: f64, offset: f64, max_edge: f64, kappa_max: f64) -> (usize, f64, f64) {
    // Lateral step 0.7·max_edge leaves √(1 − 0.49) ≈ 0.71·max_edge for the
    // longest along-track edge, which is at the fence, stretched by
    // 1 + κ_max·(width − d) relative to the running line; a 2 % allowance
    // covers the height differences the camber adds.
    let lanes = (width / (0.7 * max_edge)).ceil() as usize;
    let dn = width / lanes as f64;
    let stretch = 1.0 + kappa_max * (width - offset).max(0.0);
    let along = ((max_edge * max_edge - dn * dn).sqrt() / stretch) / 1.02;
    (lanes, dn, along)
}

/// How many triangles [`Surface::new`] makes for a lap of `lap` m (the
/// other arguments as the surface's grid steps), as a real number so that no size
/// overflows: checked against [`MAX_SURFACE_TRIANGLES`] before building.
pub fn surface_triangles(lap: f64, width: f64, offset: f64, max_edge: f64, kappa_max: f64) -> f64 {
    let (lanes, _, along) = grid_steps(width, offset, max_edge, kappa_max);
    2.0 * lanes as f64 * (lap / along).ceil()
}

/// The triangle under a point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceHit {
    /// Triangle index into [`Surface::triangles`].
    pub triangle: usize,
    /// Unit upward normal.
    pub normal: DVec3,
    /// Banking angle, rad.
    pub bank_angle: f64,
    /// Surface height at the point, m above the inside rail.
    pub height: f64,
}

/// The triangulated racing surface.
#[derive(Debug, Clone)]
pub struct Surface {
    stations: usize,
    lanes: usize,
    ds: f64,
    dn: f64,
    vertices: Vec<DVec3>,
    triangles: Vec<[u32; 3]>,
    normals: Vec<DVec3>,
    bank: Vec<f64>,
    barycentric: Vec<Barycentric>,
}

/// Plan-view barycentric coordinates of a triangle `(a, b, c)` as affine
/// functions of the point: `λ₁ = w₁·p + c₁`, `λ₂ = w₂·p + c₂`,
/// `λ₃ = 1 − λ₁ − λ₂`, so the runner lookup needs no division.
#[derive(Debug, Clone, Copy)]
struct Barycentric {
    w1: DVec2,
    c1: f64,
    w2: DVec2,
    c2: f64,
}

impl Barycentric {
    fn new(a: DVec2, b: DVec2, c: DVec2) -> Self {
        // λ₁ = (b − p) × (c − p) / det = (b × c + p × (b − c)) / det, and
        // p × d = p · (d.y, −d.x); likewise λ₂ with (c, a).
        let det = (b - a).perp_dot(c - a);
        let cross_row = |d: DVec2| DVec2::new(d.y, -d.x) / det;
        Self {
            w1: cross_row(b - c),
            c1: b.perp_dot(c) / det,
            w2: cross_row(c - a),
            c2: c.perp_dot(a) / det,
        }
    }
}

impl Surface {
    /// Triangulates the band `0 ≤ n ≤ width` of `line` with edges of at most
    /// `max_edge` m.
    pub fn new(line: &RunningLine, width: f64, camber: &CamberProfile, max_edge: f64) -> Self {
        let kappa_max = line
            .segments()
            .iter()
            .map(|s| s.kappa0.abs().max(s.kappa1.abs()))
            .fold(0.0, f64::max);
        let (lanes, dn, along) = grid_steps(width, line.offset(), max_edge, kappa_max);
        let stations = (line.lap() / along).ceil() as usize;
        let ds = line.lap() / stations as f64;
        let mut vertices = Vec::with_capacity(stations * (lanes + 1));
        for i in 0..stations {
            let s = i as f64 * ds;
            let c = camber.at(s);
            for j in 0..=lanes {
                let n = j as f64 * dn;
                let p = line.to_world(TrackCoord { s, n });
                vertices.push(DVec3::new(p.x, p.y, c * n));
            }
        }
        let vid = |i: usize, j: usize| ((i % stations) * (lanes + 1) + j) as u32;
        let mut triangles = Vec::with_capacity(stations * lanes * 2);
        for i in 0..stations {
            for j in 0..lanes {
                let (a, b, c, d) = (vid(i, j), vid(i + 1, j), vid(i + 1, j + 1), vid(i, j + 1));
                triangles.push([a, b, c]);
                triangles.push([a, c, d]);
            }
        }
        let mut normals = Vec::with_capacity(triangles.len());
        let mut bank = Vec::with_capacity(triangles.len());
        for t in &mut triangles {
            let [p1, p2, p3] = t.map(|v| vertices[v as usize]);
            let (u, v) = (p2 - p1, p3 - p1);
            // Eqs. 11-13.
            let mut n = DVec3::new(u.y * v.z - u.z * v.y, u.z * v.x - u.x * v.z, u.x * v.y - u.y * v.x);
            if n.z < 0.0 {
                n = -n;
                t.swap(1, 2);
            }
            let n = n.normalize();
            normals.push(n);
            bank.push(n.z.clamp(-1.0, 1.0).acos());
        }
        let barycentric = triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|v| vertices[v as usize].truncate());
                Barycentric::new(a, b, c)
            })
            .collect();
        Self {
            stations,
            lanes,
            ds,
            dn,
            vertices,
            triangles,
            normals,
            bank,
            barycentric,
        }
    }

    /// Vertices, m.
    pub fn vertices(&self) -> &[DVec3] {
        &self.vertices
    }

    /// Triangles as vertex indices, counter-clockwise seen from above.
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// Unit normal of triangle `t`.
    pub fn normal(&self, t: usize) -> DVec3 {
        self.normals[t]
    }

    fn hit(&self, triangle: usize, height: f64) -> SurfaceHit {
        SurfaceHit {
            triangle,
            normal: self.normals[triangle],
            bank_angle: self.bank[triangle],
            height,
        }
    }

    /// The triangle under world point `p`, whose track coordinates are `c`;
    /// `None` when `p` is off the surface.
    pub fn locate(&self, p: DVec2, c: TrackCoord) -> Option<SurfaceHit> {
        let (fs, fn_) = (c.s / self.ds, c.n / self.dn);
        let (i0, j0) = (fs.floor(), fn_.floor());
        // Quad (i, j) is split along its diagonal from (i, j) to (i + 1, j + 1):
        // triangle 0 below it in parameter space, triangle 1 above. The
        // triangle the parameters fall in almost always holds the point; the
        // other and the neighbouring quads cover the few mm where straight
        // triangle edges and curved parameter lines disagree.
        let above = usize::from(fn_ - j0 > fs - i0);
        let (i0, j0) = (i0 as i64, j0 as i64);
        for (di, dj) in [
            (0, 0),
            (0, -1),
            (0, 1),
            (-1, 0),
            (1, 0),
            (-1, -1),
            (-1, 1),
            (1, -1),
            (1, 1),
        ] {
            let j = j0 + dj;
            if j < 0 || j >= self.lanes as i64 {
                continue;
            }
            // Wrapped around the lap, with an integer division only off
            // the lap's first or last station (where the neighbours wrap).
            let stations = self.stations as i64;
            let i = match i0 + di {
                i if (0..stations).contains(&i) => i,
                -1 => stations - 1,
                i if i == stations => 0,
                i => i.rem_euclid(stations),
            } as usize;
            for k in [above, 1 - above] {
                let t = (i * self.lanes + j as usize) * 2 + k;
                if let Some(height) = self.height_in(t, p) {
                    return Some(self.hit(t, height));
                }
            }
        }
        None
    }

    /// Height at `p` if `p` lies in triangle `t` (plan view), by barycentric
    /// interpolation.
    fn height_in(&self, t: usize, p: DVec2) -> Option<f64> {
        const EPS: f64 = -1e-9;
        let w = &self.barycentric[t];
        let l1 = w.w1.dot(p) + w.c1;
        let l2 = w.w2.dot(p) + w.c2;
        let l3 = 1.0 - l1 - l2;
        if l1 < EPS || l2 < EPS || l3 < EPS {
            return None;
        }
        let [a, b, c] = self.triangles[t].map(|v| self.vertices[v as usize].z);
        Some(l1 * a + l2 * b + l3 * c)
    }
}

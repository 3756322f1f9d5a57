//! Turning RADIANCE's surface primitives into triangles: polygons by ear clipping (convex, concave,
//! and holes joined by seams), and spheres, cones, cylinders and rings with a chord tolerance.

use glam::{DVec2, DVec3};
use std::f64::consts::PI;

/// Triangles as world-space vertex triples, winding preserved (front = counter-clockwise).
pub type Triangles = Vec<[DVec3; 3]>;

/// Newell's normal of a polygon (not normalised; length = 2 × area for planar polygons).
pub fn newell_normal(pts: &[DVec3]) -> DVec3 {
    let mut n = DVec3::ZERO;
    for i in 0..pts.len() {
        let a = pts[i];
        let b = pts[(i + 1) % pts.len()];
        n += DVec3::new((a.y - b.y) * (a.z + b.z), (a.z - b.z) * (a.x + b.x), (a.x - b.x) * (a.y + b.y));
    }
    n
}

/// Ear-clip a simple polygon (possibly concave; holes joined by seams). Keeps the polygon's winding.
/// Returns the triangles and the number of degenerate pieces dropped.
pub fn triangulate_polygon(pts: &[DVec3]) -> (Triangles, usize) {
    let mut out = Vec::new();
    if pts.len() < 3 {
        return (out, 1);
    }
    let normal = newell_normal(pts);
    if normal.length() <= 0.0 {
        return (out, 1);
    }
    // Project onto the plane of the dominant normal axis, oriented so the polygon is counter-clockwise.
    let axis = normal.abs().max_position();
    let project = |p: DVec3| -> DVec2 {
        match axis {
            0 => DVec2::new(p.y, p.z) * normal.x.signum(),
            1 => DVec2::new(p.z, p.x) * normal.y.signum(),
            _ => DVec2::new(p.x, p.y) * normal.z.signum(),
        }
    };
    let p2: Vec<DVec2> = pts.iter().map(|&p| project(p)).collect();
    // The sign flip above mirrors one axis, not both: fix the orientation by the signed area.
    let area2: f64 = (0..p2.len()).map(|i| p2[i].perp_dot(p2[(i + 1) % p2.len()])).sum();
    let ccw = area2 > 0.0;
    let mut idx: Vec<usize> = (0..pts.len()).collect();
    if !ccw {
        idx.reverse();
    }
    let scale = p2.iter().fold(0.0f64, |m, p| m.max(p.abs().max_element())).max(1e-300);
    let eps = 1e-12 * scale * scale;
    let mut dropped = 0;
    let mut guard = 0;
    while idx.len() > 3 && guard < 10 * pts.len() * pts.len() + 10 {
        guard += 1;
        let n = idx.len();
        let mut clipped = false;
        for i in 0..n {
            let (ia, ib, ic) = (idx[(i + n - 1) % n], idx[i], idx[(i + 1) % n]);
            let (a, b, c) = (p2[ia], p2[ib], p2[ic]);
            let cross = (b - a).perp_dot(c - b);
            if cross.abs() <= eps {
                // Collinear vertex (or a seam's zero-width spike): remove it without a triangle.
                if (b - a).dot(c - b) >= 0.0 || (a - c).length_squared() <= eps {
                    idx.remove(i);
                    clipped = true;
                    break;
                }
                continue;
            }
            if cross < 0.0 {
                continue; // reflex
            }
            let inside = idx.iter().any(|&j| {
                if j == ia || j == ib || j == ic {
                    return false;
                }
                let p = p2[j];
                if p == a || p == b || p == c {
                    return false; // seam duplicates of the ear's own corners
                }
                (b - a).perp_dot(p - a) > eps && (c - b).perp_dot(p - b) > eps && (a - c).perp_dot(p - c) > eps
            });
            if inside {
                continue;
            }
            push_tri(&mut out, &mut dropped, pts, [ia, ib, ic], ccw);
            idx.remove(i);
            clipped = true;
            break;
        }
        if !clipped {
            // Self-intersecting input: fall back to a fan over what is left so no area is lost silently.
            for k in 1..idx.len() - 1 {
                push_tri(&mut out, &mut dropped, pts, [idx[0], idx[k], idx[k + 1]], ccw);
            }
            return (out, dropped);
        }
    }
    if idx.len() == 3 {
        push_tri(&mut out, &mut dropped, pts, [idx[0], idx[1], idx[2]], ccw);
    }
    (out, dropped)
}

fn push_tri(out: &mut Triangles, dropped: &mut usize, pts: &[DVec3], t: [usize; 3], ccw: bool) {
    let (a, b, c) = if ccw { (pts[t[0]], pts[t[1]], pts[t[2]]) } else { (pts[t[2]], pts[t[1]], pts[t[0]]) };
    let n = (b - a).cross(c - a);
    let scale = (b - a).length_squared().max((c - a).length_squared());
    if n.length_squared() <= 1e-24 * scale * scale || scale == 0.0 {
        *dropped += 1;
        return;
    }
    out.push([a, b, c]);
}

/// Segments around a circle of radius `r` so the chord's sagitta stays under `tol`.
pub fn segments_for(r: f64, tol: f64) -> usize {
    if r <= 0.0 {
        return 3;
    }
    let x = (1.0 - (tol / r).min(1.0)).clamp(-1.0, 1.0);
    let n = (PI / x.acos()).ceil();
    (n as usize).clamp(8, 512)
}

/// An orthonormal pair perpendicular to `axis`.
fn perpendicular_pair(axis: DVec3) -> (DVec3, DVec3) {
    let a = axis.normalize();
    let helper = if a.x.abs() < 0.9 { DVec3::X } else { DVec3::Y };
    let u = a.cross(helper).normalize();
    let v = a.cross(u);
    (u, v)
}

/// A sphere (outward normals) or bubble (`inward`).
pub fn sphere(center: DVec3, r: f64, tol: f64, inward: bool) -> Triangles {
    let n_lon = segments_for(r, tol);
    let n_lat = (n_lon / 2).max(4);
    let point = |i: usize, j: usize| -> DVec3 {
        let theta = PI * i as f64 / n_lat as f64;
        let phi = 2.0 * PI * j as f64 / n_lon as f64;
        center + r * DVec3::new(theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos())
    };
    let mut out = Vec::new();
    for i in 0..n_lat {
        for j in 0..n_lon {
            let (a, b, c, d) = (point(i, j), point(i + 1, j), point(i + 1, j + 1), point(i, j + 1));
            // Outward winding: (a, b, c) seen from outside is counter-clockwise.
            if i != 0 {
                out.push(orient([a, b, d], inward));
            }
            if i != n_lat - 1 {
                out.push(orient([b, c, d], inward));
            }
        }
    }
    out
}

fn orient(t: [DVec3; 3], flip: bool) -> [DVec3; 3] {
    if flip { [t[0], t[2], t[1]] } else { t }
}

/// A cone frustum side (cone: outward normals, cup: inward), no end caps, as RADIANCE's cone.
/// Cylinders and tubes are cones with equal radii.
pub fn cone(p0: DVec3, p1: DVec3, r0: f64, r1: f64, tol: f64, inward: bool) -> Triangles {
    let axis = p1 - p0;
    let (u, v) = perpendicular_pair(axis);
    let n = segments_for(r0.abs().max(r1.abs()), tol);
    let ring = |c: DVec3, r: f64, j: usize| -> DVec3 {
        let phi = 2.0 * PI * j as f64 / n as f64;
        c + r * (phi.cos() * u + phi.sin() * v)
    };
    let mut out = Vec::new();
    for j in 0..n {
        let (a, b) = (ring(p0, r0, j), ring(p0, r0, j + 1));
        let (c, d) = (ring(p1, r1, j + 1), ring(p1, r1, j));
        // (u, v, axis) is right-handed, so (a, b, c) winds counter-clockwise seen from outside.
        if r0 != 0.0 {
            out.push(orient([a, b, c], inward));
        }
        if r1 != 0.0 {
            out.push(orient([a, c, d], inward));
        }
    }
    out
}

/// A ring (annulus, or disc when r0 = 0) facing `normal`.
pub fn ring(center: DVec3, normal: DVec3, r0: f64, r1: f64, tol: f64) -> Triangles {
    let (u, v) = perpendicular_pair(normal);
    let n = segments_for(r1, tol);
    let at = |r: f64, j: usize| -> DVec3 {
        let phi = 2.0 * PI * j as f64 / n as f64;
        center + r * (phi.cos() * u + phi.sin() * v)
    };
    let mut out = Vec::new();
    for j in 0..n {
        let (a, b) = (at(r1, j), at(r1, j + 1));
        if r0 <= 0.0 {
            out.push([center, a, b]);
        } else {
            let (c, d) = (at(r0, j + 1), at(r0, j));
            out.push([d, a, b]);
            out.push([d, b, c]);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn area(t: &Triangles) -> DVec3 {
        t.iter().map(|t| 0.5 * (t[1] - t[0]).cross(t[2] - t[0])).sum()
    }

    #[test]
    fn concave_polygon_keeps_area_and_winding() {
        // An L shape in the xy plane, counter-clockwise seen from +z: area 3.
        let pts = [(0., 0.), (2., 0.), (2., 1.), (1., 1.), (1., 2.), (0., 2.)].map(|(x, y)| DVec3::new(x, y, 0.0));
        let (t, dropped) = triangulate_polygon(&pts);
        assert_eq!(dropped, 0);
        assert_eq!(t.len(), 4);
        let a = area(&t);
        assert!((a.z - 3.0).abs() < 1e-12 && a.x.abs() < 1e-12);
    }

    #[test]
    fn clockwise_polygon_faces_down() {
        let pts = [(0., 0.), (0., 1.), (1., 1.), (1., 0.)].map(|(x, y)| DVec3::new(x, y, 5.0));
        let (t, _) = triangulate_polygon(&pts);
        assert!((area(&t).z + 1.0).abs() < 1e-12);
    }

    #[test]
    fn polygon_with_hole_by_seam() {
        // 4x4 square with a 2x2 hole joined by a seam from (0,0)→(1,1).
        let p = [(0., 0.), (4., 0.), (4., 4.), (0., 4.), (0., 0.), (1., 1.), (1., 3.), (3., 3.), (3., 1.), (1., 1.)]
            .map(|(x, y)| DVec3::new(x, y, 0.0));
        let (t, _) = triangulate_polygon(&p);
        assert!((area(&t).z - 12.0).abs() < 1e-9, "area {}", area(&t).z);
    }

    #[test]
    fn sphere_area_and_orientation() {
        let t = sphere(DVec3::ZERO, 1.0, 1e-3, false);
        let total: f64 = t.iter().map(|t| 0.5 * (t[1] - t[0]).cross(t[2] - t[0]).length()).sum();
        assert!((total - 4.0 * PI).abs() / (4.0 * PI) < 0.01);
        // Outward: the normal of each triangle points away from the centre.
        assert!(t.iter().all(|t| (t[1] - t[0]).cross(t[2] - t[0]).dot(t[0] + t[1] + t[2]) > 0.0));
        let b = sphere(DVec3::ZERO, 1.0, 1e-3, true);
        assert!(b.iter().all(|t| (t[1] - t[0]).cross(t[2] - t[0]).dot(t[0] + t[1] + t[2]) < 0.0));
    }

    #[test]
    fn cylinder_faces_outward_and_ring_faces_normal() {
        let t = cone(DVec3::ZERO, DVec3::Z, 1.0, 1.0, 1e-3, false);
        assert!(t.iter().all(|t| {
            let c = (t[0] + t[1] + t[2]) / 3.0;
            (t[1] - t[0]).cross(t[2] - t[0]).dot(DVec3::new(c.x, c.y, 0.0)) > 0.0
        }));
        let r = ring(DVec3::ZERO, DVec3::Y, 0.5, 1.0, 1e-3);
        let a = area(&r);
        assert!(a.y > 0.0 && (a.y - PI * 0.75).abs() / (PI * 0.75) < 0.01);
    }
}

//! Tests of the ground index: what it readies, and when, and that the grid it builds as rays
//! need it finds what a search of every triangle finds.

use rapier3d::geometry::Ray;
use rapier3d::parry::query::RayCast;
use rapier3d::parry::shape::Triangle;

use super::*;
use crate::track::Track;

fn silverstone() -> (Track, GroundIndex) {
    let track = crate::bundled_track("silverstone").expect("a bundled track");
    let ground = GroundIndex::new(crate::mesh::build_geometry(&track).ground);
    (track, ground)
}

fn facets_ready(ground: &GroundIndex) -> usize {
    ground.facets.iter().filter(|f| f.get().is_some()).count()
}

#[test]
fn meshes_are_readied_only_when_a_ray_needs_them() {
    let (track, ground) = silverstone();
    let meshes = ground.meshes().len();
    assert!(meshes > 100, "{meshes} meshes");
    assert_eq!((ground.grid.listed(), facets_ready(&ground)), (0, 0));
    // A wheel's ray on the road at the start line: the grid lists the meshes whose extent
    // covers the ray's cell (the road, run-off and terrain of a stretch or two), and the
    // height comes from the grid alone.
    let p = track.samples()[0].position;
    let (tri, z, source) = ground
        .height_below(p.x, p.y, p.z + 1.0, p.z - 1.0, None)
        .expect("the road");
    assert_eq!(
        (ground.kind(tri.mesh), source),
        (SurfaceKind::Road, HitSource::Grid)
    );
    assert!((z - p.z).abs() < 0.05, "{z} against {}", p.z);
    let listed = ground.grid.listed();
    assert!((1..=12).contains(&listed), "{listed} of {meshes} listed");
    assert_eq!(facets_ready(&ground), 0);
    // A hit's normal, and the next step's cached test, need the mesh's own triangles.
    let (hit, _) = ground
        .cast(&(p + Vector3::z()), &-Vector3::z(), 2.0, None)
        .expect("the road");
    assert_eq!(hit.triangle, tri);
    assert_eq!(facets_ready(&ground), 1);
    let again = ground.height_below(p.x, p.y, p.z + 1.0, p.z - 1.0, Some(tri));
    assert_eq!(again, Some((tri, z, HitSource::Cached)));
    assert_eq!((ground.grid.listed(), facets_ready(&ground)), (listed, 1));
}

/// Every triangle of every mesh, tested one by one: the nearest hit, the first in the
/// meshes' order of two at the same distance.
fn nearest_of_all(
    ground: &GroundIndex,
    origin: &Vector3<f64>,
    direction: &Vector3<f64>,
    range: f64,
) -> Option<(TriangleRef, u64)> {
    let ray = Ray::new(to_glam(origin), to_glam(direction));
    let mut best: Option<(TriangleRef, f64)> = None;
    for (m, mesh) in ground.meshes().iter().enumerate() {
        for (n, t) in mesh.triangles.iter().enumerate() {
            let [a, b, c] = ground_grid::corners(mesh, t).map(|v| to_glam(&v));
            let Some(hit) =
                Triangle::new(a, b, c).cast_local_ray_and_get_normal(&ray, range, false)
            else {
                continue;
            };
            if best.is_none_or(|(_, d)| hit.time_of_impact < d) {
                let at = TriangleRef {
                    mesh: m as u32,
                    triangle: n as u32,
                };
                best = Some((at, hit.time_of_impact));
            }
        }
    }
    best.map(|(at, d)| (at, d.to_bits()))
}

#[test]
fn the_grid_built_as_rays_need_it_finds_the_nearest_of_all_the_triangles() {
    let (track, ground) = silverstone();
    let mut state = 0x2545_f491_4f6c_dd1d_u64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut hits = 0;
    for k in 0..300 {
        let (centre, _, width) = track.at_distance(next() * track.length());
        let spread = 2.0 * width + 60.0;
        let origin = centre
            + Vector3::new(
                (next() - 0.5) * spread,
                (next() - 0.5) * spread,
                0.5 + next() * 3.0,
            );
        let direction = if k % 3 == 0 {
            Vector3::new(next() - 0.5, next() - 0.5, -0.5).normalize()
        } else {
            -Vector3::z()
        };
        let grid = ground
            .cast_uncached(&origin, &direction, 20.0)
            .map(|h| (h.triangle, h.distance.to_bits()));
        assert_eq!(
            grid,
            nearest_of_all(&ground, &origin, &direction, 20.0),
            "ray {k} from {origin:?} along {direction:?}"
        );
        hits += usize::from(grid.is_some());
    }
    assert!(hits > 200, "{hits} of 300 rays hit");
}

#[test]
fn a_lap_readies_the_meshes_by_the_road_where_wheels_change_mesh() {
    // Wheels mostly find their ground on the triangle they touched last, or a neighbour;
    // the grid is walked where they move onto another mesh, so a lap of the circuit
    // lists a fraction of the meshes and readies the triangles of fewer still.
    let track = crate::bundled_track("silverstone").expect("a bundled track");
    let mut field = crate::workload::FollowerField::rolling(track, 4).expect("a grid");
    let start = field.world().track().samples()[0].position;
    let mut far = 0.0f64;
    for _ in 0..60 * 120 {
        field.step();
        let car = field.world().cars()[0].pose().position;
        far = far.max((car - start).norm());
    }
    let ground = field.world().ground();
    let meshes = ground.meshes().len();
    let (listed, ready) = (ground.grid.listed(), facets_ready(ground));
    assert!(far > 500.0, "the cars drove {far} m from the start");
    assert!(
        listed > 10 && listed < meshes / 2,
        "{listed} of {meshes} listed"
    );
    assert!(
        ready > 3 && ready < meshes / 8,
        "{ready} of {meshes} readied"
    );
}

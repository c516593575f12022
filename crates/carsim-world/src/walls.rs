//! Walls as rapier colliders (thin boxes along the road edges) and the swept test of a car's
//! box against them.

use nalgebra::{Vector2, Vector3};
use rapier3d::dynamics::{IntegrationParameters, RigidBodySet};
use rapier3d::geometry::{BroadPhaseBvh, ColliderBuilder, ColliderHandle, ColliderSet, Cuboid};
use rapier3d::math::{Matrix, Pose, Rotation};
use rapier3d::parry::query::{self, DefaultQueryDispatcher, ShapeCastOptions};
use rapier3d::pipeline::QueryFilter;

use crate::convert::{to_glam, to_na};
use crate::mesh::WallBox;

/// An oriented box: a car's collider or a wall.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrientedBox {
    /// Centre, m.
    pub centre: Vector3<f64>,
    /// Orthonormal axes (forward, left, up for a car).
    pub axes: [Vector3<f64>; 3],
    /// Half extents along the axes, m.
    pub half_extents: Vector3<f64>,
}

impl OrientedBox {
    fn pose(&self) -> Pose {
        let m = Matrix::from_cols(
            to_glam(&self.axes[0]),
            to_glam(&self.axes[1]),
            to_glam(&self.axes[2]),
        );
        Pose::from_parts(to_glam(&self.centre), Rotation::from_mat3(&m).normalize())
    }

    fn cuboid(&self) -> Cuboid {
        Cuboid::new(to_glam(&self.half_extents))
    }

    /// Radius of the sphere around the box, m.
    pub fn bounding_radius(&self) -> f64 {
        self.half_extents.norm()
    }
}

/// The first wall a moving box meets.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepHit {
    /// Fraction of the motion done at first contact, 0..1.
    pub fraction: f64,
    /// Horizontal unit normal of the wall, pointing away from it (into the road).
    pub normal: Vector2<f64>,
}

/// A penetration of a box into a wall.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Penetration {
    /// Horizontal unit normal pointing out of the wall.
    pub normal: Vector2<f64>,
    /// How deep, m.
    pub depth: f64,
}

/// The walls.
pub struct WallIndex {
    boxes: Vec<WallBox>,
    handles: Vec<ColliderHandle>,
    colliders: ColliderSet,
    bodies: RigidBodySet,
    broad_phase: BroadPhaseBvh,
}

impl std::fmt::Debug for WallIndex {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("WallIndex")
            .field("boxes", &self.boxes.len())
            .finish()
    }
}

fn horizontal(v: &Vector3<f64>) -> Option<Vector2<f64>> {
    let h = Vector2::new(v.x, v.y);
    let n = h.norm();
    (n > 1e-9).then(|| h / n)
}

impl WallIndex {
    /// Colliders for the wall boxes.
    pub fn new(boxes: Vec<WallBox>) -> Self {
        let mut colliders = ColliderSet::new();
        let mut handles = Vec::with_capacity(boxes.len());
        for (i, wall) in boxes.iter().enumerate() {
            let as_box = OrientedBox {
                centre: wall.centre,
                axes: wall.axes,
                half_extents: wall.half_extents,
            };
            let builder = ColliderBuilder::cuboid(
                wall.half_extents.x,
                wall.half_extents.y,
                wall.half_extents.z,
            )
            .position(as_box.pose())
            .user_data(i as u128);
            handles.push(colliders.insert(builder));
        }
        let bodies = RigidBodySet::new();
        let mut broad_phase = BroadPhaseBvh::new();
        broad_phase.update(
            &IntegrationParameters::default(),
            &colliders,
            &bodies,
            &handles,
            &[],
            &mut Vec::new(),
        );
        WallIndex {
            boxes,
            handles,
            colliders,
            bodies,
            broad_phase,
        }
    }

    /// The wall boxes.
    pub fn boxes(&self) -> &[WallBox] {
        &self.boxes
    }

    /// Sweeps `car` along `motion` (its rotation held) and returns the first wall contact.
    pub fn sweep(&self, car: &OrientedBox, motion: &Vector3<f64>) -> Option<SweepHit> {
        if motion.norm_squared() < 1e-18 {
            return None;
        }
        let pipeline = self.broad_phase.as_query_pipeline(
            &DefaultQueryDispatcher,
            &self.bodies,
            &self.colliders,
            QueryFilter::default(),
        );
        let options = ShapeCastOptions {
            max_time_of_impact: 1.0,
            target_distance: 0.0,
            stop_at_penetration: false,
            compute_impact_geometry_on_penetration: true,
        };
        let (_, hit) = pipeline.cast_shape(&car.pose(), to_glam(motion), &car.cuboid(), options)?;
        let normal = horizontal(&to_na(hit.normal1))?;
        // A wall the box is leaving does not stop it.
        if normal.dot(&motion.xy()) >= 0.0 {
            return None;
        }
        Some(SweepHit {
            fraction: hit.time_of_impact.clamp(0.0, 1.0),
            normal,
        })
    }

    /// Every wall the box overlaps, with the depth and the way out.
    pub fn penetrations(&self, car: &OrientedBox) -> Vec<Penetration> {
        let pipeline = self.broad_phase.as_query_pipeline(
            &DefaultQueryDispatcher,
            &self.bodies,
            &self.colliders,
            QueryFilter::default(),
        );
        let pose = car.pose();
        let shape = car.cuboid();
        let mut found = Vec::new();
        for (_, collider) in pipeline.intersect_shape(pose, &shape) {
            let Ok(Some(contact)) =
                query::contact(&pose, &shape, collider.position(), collider.shape(), 0.0)
            else {
                continue;
            };
            if contact.dist >= 0.0 {
                continue;
            }
            // normal2 is the wall's outward normal at the contact.
            if let Some(normal) = horizontal(&to_na(contact.normal2)) {
                found.push(Penetration {
                    normal,
                    depth: -contact.dist,
                });
            }
        }
        found
    }

    /// Number of wall colliders.
    pub fn len(&self) -> usize {
        self.handles.len()
    }

    /// Whether there are no walls.
    pub fn is_empty(&self) -> bool {
        self.handles.is_empty()
    }
}

/// Overlap of two boxes: the normal from `a` toward `b` (horizontal) and the depth.
pub fn box_overlap(a: &OrientedBox, b: &OrientedBox) -> Option<Penetration> {
    let contact = query::contact(&a.pose(), &a.cuboid(), &b.pose(), &b.cuboid(), 0.0).ok()??;
    if contact.dist >= 0.0 {
        return None;
    }
    let normal = horizontal(&to_na(contact.normal1))?;
    Some(Penetration {
        normal,
        depth: -contact.dist,
    })
}

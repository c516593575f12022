//! What every world on one track shares, built once: the track, its ground meshes with the
//! grid their rays search (each mesh readied the first time a ray needs it), and the wall
//! colliders. Worlds hold it behind an `Arc`, so a thousand
//! worlds on one track (a vectorised learning environment, a sweep) cost one copy of it.

use std::sync::{Arc, OnceLock};

use carsim_core::util::Fnv1a64;

use crate::ground::GroundIndex;
use crate::mesh::{self, Mesh, TrackGeometry};
use crate::track::Track;
use crate::walls::WallIndex;

/// A track with its colliders.
#[derive(Debug)]
pub struct TrackStatics {
    track: Track,
    ground: GroundIndex,
    walls: WallIndex,
    /// The digest of the track and its geometry, worked out when first asked for: only
    /// snapshots need it, and hashing every vertex was a tenth of building a circuit's world.
    id: OnceLock<u64>,
}

impl TrackStatics {
    /// Meshes the track and builds its colliders.
    pub fn new(track: Track) -> Arc<Self> {
        let geometry = mesh::build_geometry(&track);
        TrackStatics::from_geometry(track, geometry)
    }

    /// The same from geometry built (or altered) by the caller: tests use it to cut holes in
    /// the road.
    pub fn from_geometry(track: Track, geometry: TrackGeometry) -> Arc<Self> {
        let TrackGeometry { ground, walls } = geometry;
        Arc::new(TrackStatics {
            ground: GroundIndex::new(ground),
            walls: WallIndex::new(walls),
            track,
            id: OnceLock::new(),
        })
    }

    /// The track.
    pub fn track(&self) -> &Track {
        &self.track
    }

    /// The ground meshes (road and terrain) and ray casts against them.
    pub fn ground(&self) -> &GroundIndex {
        &self.ground
    }

    /// The wall boxes and sweeps against them.
    pub fn walls(&self) -> &WallIndex {
        &self.walls
    }

    /// A digest of the track and its geometry: a snapshot taken on one track is refused on
    /// another.
    pub fn id(&self) -> u64 {
        *self
            .id
            .get_or_init(|| identity(&self.track, self.ground.meshes(), self.walls.len()))
    }
}

/// The digest of a track and its geometry (the meshes with triangles, and how many walls).
fn identity(track: &Track, ground: &[Mesh], walls: usize) -> u64 {
    let mut h = Fnv1a64::new();
    for s in &track.samples {
        for v in [s.position.x, s.position.y, s.position.z, s.width, s.bank] {
            h.float(v);
        }
    }
    h.word(track.gates.len() as u64);
    for m in ground {
        h.word(m.triangles.len() as u64);
        for v in &m.vertices {
            h.float(v.x + v.y + v.z);
        }
    }
    h.word(walls as u64);
    h.finish()
}

impl From<Track> for Arc<TrackStatics> {
    /// A track meshed with its colliders, ready to be shared (see [`TrackStatics::new`]).
    fn from(track: Track) -> Self {
        TrackStatics::new(track)
    }
}

//! A physics step allocates nothing: the world reuses its event buffer, the race its own and
//! its standings, and the timers have room for their laps. The ground readies each of its
//! meshes for the wheels' rays the first time one needs it (a few allocations per mesh, once
//! per track, shared by every world on it), so each test first drives over the track it counts. Measured with a counting allocator
//! (per thread, so other tests cannot disturb the count).
#![allow(unsafe_code)] // a global allocator, and a signal sent to a child, need it

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use std::sync::Arc;

use carsim::prelude::*;
use carsim::world::TrackStatics;

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

// SAFETY: every call is passed to the system allocator unchanged; the counter is a
// const-initialised thread local, which needs no allocation of its own.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        // SAFETY: the caller's layout is passed on as it came.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `System.alloc` with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        // SAFETY: as for `dealloc`, and `new_size` is the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> u64 {
    ALLOCATIONS.with(Cell::get)
}

/// What the counted steps did, so each test can check that the part of the step it claims to
/// cover actually ran.
#[derive(Debug, Default)]
struct Counted {
    /// Allocations in the steps that completed no lap.
    allocations: u64,
    /// Steps counted.
    steps: usize,
    /// Wall hits seen (in any step).
    wall_hits: usize,
    /// Gear shifts seen.
    shifts: usize,
    /// Gates passed.
    gates: usize,
}

/// Steps `race` `steps` times and counts the allocations of the steps that completed no lap
/// (a completed lap hands out its splits, once a minute or so), and how many steps those were.
fn count(race: &mut Race, steps: usize) -> Counted {
    let mut counted = Counted::default();
    for _ in 0..steps {
        let before = allocations();
        race.step();
        let used = allocations() - before;
        let mut lap_done = false;
        for event in race.events() {
            match event {
                RaceEvent::Timing {
                    event: carsim::race::timing::TimingEvent::LapCompleted(_),
                    ..
                }
                | RaceEvent::RaceOver => lap_done = true,
                RaceEvent::Timing {
                    event: carsim::race::timing::TimingEvent::GatePassed { .. },
                    ..
                } => counted.gates += 1,
                RaceEvent::World(e) => match e.kind {
                    carsim::world::WorldEventKind::WallHit { .. } => counted.wall_hits += 1,
                    carsim::world::WorldEventKind::Shift(_) => counted.shifts += 1,
                    _ => {}
                },
                _ => {}
            }
        }
        if !lap_done {
            counted.allocations += used;
            counted.steps += 1;
        }
    }
    counted
}

#[test]
fn the_counting_allocator_counts_allocations_on_this_thread() {
    // The positive control: without it, an allocator that counted nothing (or counted on
    // another thread) would make the tests below pass whatever the step does.
    let before = allocations();
    let grown: Vec<u64> = std::hint::black_box((0..100).collect());
    let mut text = String::new();
    text.push_str(std::hint::black_box("more than nothing"));
    assert!(
        allocations() >= before + 2,
        "{} allocations counted for a Vec and a String",
        allocations() - before
    );
    assert_eq!(grown.len() + text.len(), 117);
}

#[test]
fn race_steps_allocate_nothing() {
    // The hill has walls close to the line and hills; with four cars over 90 s every part of
    // the step runs: shifts, gates, wall sweeps near the edges, the AI, the standings.
    let statics = TrackStatics::new(carsim::world::bundled_track("hill").unwrap());
    let race = || {
        Race::new(
            Arc::clone(&statics),
            CarParams::boxster_s(),
            RaceConfig::default(),
        )
        .unwrap()
    };
    let first = count(&mut race(), 9_300);
    let counted = count(&mut race(), 9_300);
    assert!(counted.steps > 9_000, "{counted:?}");
    assert!(counted.shifts >= 8, "the gearboxes shifted: {counted:?}");
    assert!(counted.gates >= 8, "the cars passed gates: {counted:?}");
    assert_eq!(counted.allocations, 0, "{counted:?}");
    // The first race readied the meshes along its line: a few allocations a mesh, no more.
    let meshes = statics.ground().meshes().len() as u64;
    assert!(
        first.allocations > 0 && first.allocations <= 4 * meshes,
        "{} allocations readying {meshes} meshes",
        first.allocations
    );
}

#[test]
fn an_externally_driven_car_against_the_walls_allocates_nothing() {
    // Steering into the wall: the sweep, the response and the push-out run every step.
    let statics = TrackStatics::new(carsim::world::bundled_track("oval").unwrap());
    let into_the_wall = || {
        let config = RaceConfig::default()
            .with_player(PlayerDriver::External)
            .with_countdown(0.0)
            .with_opponents(0);
        let mut race = Race::new(Arc::clone(&statics), CarParams::boxster_s(), config).unwrap();
        let player = race.player();
        race.set_controls(
            player,
            Controls {
                throttle: 1.0,
                steer: 1.0,
                ..Controls::default()
            },
        )
        .unwrap();
        race
    };
    count(&mut into_the_wall(), 3_000);
    let counted = count(&mut into_the_wall(), 3_000);
    assert!(
        counted.wall_hits >= 1,
        "the car must reach the wall for this test to mean anything: {counted:?}"
    );
    assert_eq!(counted.allocations, 0, "{counted:?}");
}

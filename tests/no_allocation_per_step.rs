//! A physics step allocates nothing: the world reuses its event buffer, the race its own and
//! its standings, and the timers have room for their laps. Measured with a counting allocator
//! (per thread, so other tests cannot disturb the count).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use carsim::prelude::*;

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

/// Steps `race` `steps` times and counts the allocations of the steps that completed no lap
/// (a completed lap hands out its splits, once a minute or so), and how many steps those were.
fn count(race: &mut Race, steps: usize) -> (u64, usize) {
    let (mut total, mut counted) = (0, 0);
    for _ in 0..steps {
        let before = allocations();
        race.step();
        let used = allocations() - before;
        let lap_done = race.events().iter().any(|e| {
            matches!(
                e,
                RaceEvent::Timing {
                    event: carsim::race::TimingEvent::LapCompleted(_),
                    ..
                } | RaceEvent::RaceOver
            )
        });
        if !lap_done {
            total += used;
            counted += 1;
        }
    }
    (total, counted)
}

#[test]
fn race_steps_allocate_nothing() {
    // The hill has walls close to the line and hills; with four cars over 90 s every part of
    // the step runs: shifts, gates, wall sweeps near the edges, the AI, the standings.
    let track = carsim::world::bundled_track("hill").unwrap().unwrap();
    let mut race = Race::new(track, CarParams::boxster_s(), RaceConfig::default()).unwrap();
    let (allocated, steps) = count(&mut race, 9_300);
    assert!(steps > 9_000);
    assert_eq!(allocated, 0, "{allocated} allocations in {steps} steps");
}

#[test]
fn an_externally_driven_car_against_the_walls_allocates_nothing() {
    // Steering into the wall: the sweep, the response and the push-out run every step.
    let track = carsim::world::bundled_track("oval").unwrap().unwrap();
    let config = RaceConfig::default()
        .with_player(PlayerDriver::External)
        .with_countdown(0.0)
        .with_opponents(0);
    let mut race = Race::new(track, CarParams::boxster_s(), config).unwrap();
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
    let (allocated, steps) = count(&mut race, 3_000);
    let hits = race.world().cars()[0].contact_stats();
    assert_eq!(
        allocated, 0,
        "{allocated} allocations in {steps} steps ({hits:?})"
    );
}

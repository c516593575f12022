//! Embedding carsim-core: drive a Boxster S up a 5 % grade, then brake to a stop.
//! Run with `cargo run -p carsim --example embed`.

use carsim::core::{Car, CarParams, Controls, Ground};

fn main() -> Result<(), carsim::core::ParamsError> {
    let mut car = Car::new(CarParams::boxster_s())?;
    let uphill = Ground::sloped(carsim::core::math::atan(0.05));
    let dt = 0.01;
    for step in 0..2000 {
        // Full throttle with a gentle left curve for 15 s, then full brake.
        let controls = if step < 1500 {
            Controls {
                throttle: 1.0,
                steer: 0.02,
                ..Controls::default()
            }
        } else {
            Controls::full_brake()
        };
        let outcome = car.step(dt, &controls, &uphill);
        if let Some(shift) = outcome.shift {
            println!(
                "{:5.2} s  shift {} → {} at {:.0} rpm",
                car.state().time,
                shift.from,
                shift.to,
                shift.rpm_before
            );
        }
    }
    let s = car.state();
    println!(
        "after {:.0} s: {:.1} km/h, gear {}, at ({:.0}, {:.0}) m, {:.0} m driven",
        s.time,
        s.speed * 3.6,
        s.gear,
        s.position.x,
        s.position.y,
        s.distance
    );
    Ok(())
}

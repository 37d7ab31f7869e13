//! The sweep: a grid runs on several threads to exactly the measures of a one-thread run,
//! the passive run is shared by the points of a road, and theta reaches the plant.

use active_suspension::sweep::{run, Grid};

#[test]
fn parallel_sweep_equals_serial_and_theta_matters() {
    let mut base = active_suspension::scenario::load_named("iso8608-class-c").expect("loads");
    base.duration = 1.5;
    let grid = Grid {
        classes: vec!['B', 'D'],
        speeds: vec![15.0],
        thetas: vec![0.5, 2.0],
    };
    let parallel = run(&base, &grid, 2, &|| {}).expect("runs");
    let serial = run(&base, &grid, 1, &|| {}).expect("runs");
    assert_eq!(parallel.rows.len(), 4);
    for (p, s) in parallel.rows.iter().zip(&serial.rows) {
        assert_eq!((p.class, p.speed, p.theta), (s.class, s.speed, s.theta));
        let (pa, sa) = (
            p.active.as_ref().expect("active"),
            s.active.as_ref().expect("active"),
        );
        assert_eq!(
            pa,
            sa,
            "threads changed the result at {:?}",
            (p.class, p.theta)
        );
        assert_eq!(
            p.passive.as_ref().expect("passive"),
            s.passive.as_ref().expect("passive")
        );
    }
    // the two thetas of one road share the passive run, and differ in the active one
    let (a, b) = (&parallel.rows[0], &parallel.rows[1]);
    assert_eq!(a.passive.as_ref().ok(), b.passive.as_ref().ok());
    assert_ne!(
        a.active.as_ref().map(|m| m.rms_body_acceleration).ok(),
        b.active.as_ref().map(|m| m.rms_body_acceleration).ok()
    );
}

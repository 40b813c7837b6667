//! The motor reference: what each servo is asked to reach at every physics
//! step.
//!
//! Every control period the timeline gives a new command (its value at the
//! end of the period); the reference moves towards it linearly over the
//! period's physics steps, as NAOqi's DCM interpolates timed commands, but
//! never faster than the joint's speed limit (`velocity_rad_s`). The motor
//! tracks the reference's position and velocity with a torque-capped
//! spring-damper.

/// One joint's reference.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Reference {
    /// rad.
    pub position: f64,
    /// rad/s.
    pub velocity: f64,
    /// Speed cap, rad/s.
    max_speed: f64,
}

impl Reference {
    pub fn new(position: f64, max_speed: f64) -> Reference {
        Reference { position, velocity: 0.0, max_speed }
    }

    /// Moves towards `target` for `dt` seconds at most at the speed cap.
    #[cfg(test)]
    pub fn advance(&mut self, target: f64, dt: f64) {
        self.advance_at_most(target, dt, self.max_speed);
    }

    /// Moves towards `target` for `dt` seconds at most at `speed` rad/s (and
    /// never faster than the speed cap).
    pub fn advance_at_most(&mut self, target: f64, dt: f64, speed: f64) {
        let cap = self.max_speed.min(speed);
        let step = (target - self.position).clamp(-cap * dt, cap * dt);
        self.position += step;
        self.velocity = step / dt;
    }

    /// The speed cap, rad/s.
    pub fn max_speed(&self) -> f64 {
        self.max_speed
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_reference_is_rate_limited() {
        let mut r = Reference::new(0.0, 2.0);
        r.advance(1.0, 0.01);
        assert!((r.position - 0.02).abs() < 1e-12 && (r.velocity - 2.0).abs() < 1e-9);
        r.advance(0.021, 0.01);
        assert!((r.position - 0.021).abs() < 1e-12 && (r.velocity - 0.1).abs() < 1e-9);
        r.advance(-5.0, 0.01);
        assert!((r.velocity + 2.0).abs() < 1e-9);
    }
}

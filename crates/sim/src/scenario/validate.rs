//! Checks that a parsed scenario describes a possible experiment, naming the key
//! path of the first value that does not.

use super::{Scenario, WallKind};

/// Why a scenario was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("{file}: cannot read: {message}")]
    Io {
        /// The file.
        file: String,
        /// What the operating system said.
        message: String,
    },
    /// The file is not TOML of the scenario's shape (syntax, unknown key, wrong type).
    #[error("{file}: {message}")]
    Parse {
        /// The file.
        file: String,
        /// The parser's message, with line and column.
        message: String,
    },
    /// A value is impossible.
    #[error("{file}: `{path}`: {reason}")]
    Invalid {
        /// The file.
        file: String,
        /// The key path, e.g. `arena.walls[2].height`.
        path: String,
        /// Why the value cannot be.
        reason: String,
    },
}

impl ScenarioError {
    pub(crate) fn in_file(self, origin: &str) -> Self {
        match self {
            Self::Invalid { path, reason, .. } => Self::Invalid {
                file: origin.to_owned(),
                path,
                reason,
            },
            other => other,
        }
    }
}

fn invalid(path: impl Into<String>, reason: impl Into<String>) -> ScenarioError {
    ScenarioError::Invalid {
        file: String::new(),
        path: path.into(),
        reason: reason.into(),
    }
}

fn positive(path: &str, v: f64) -> Result<(), ScenarioError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(invalid(path, format!("must be a positive number, is {v}")))
    }
}

fn non_negative(path: &str, v: f64) -> Result<(), ScenarioError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(invalid(path, format!("must be zero or more, is {v}")))
    }
}

fn fraction(path: &str, v: f64, open_top: bool) -> Result<(), ScenarioError> {
    let ok = v.is_finite() && v >= 0.0 && if open_top { v < 1.0 } else { v <= 1.0 };
    if ok {
        Ok(())
    } else {
        let top = if open_top { "below 1" } else { "at most 1" };
        Err(invalid(path, format!("must be from 0 to {top}, is {v}")))
    }
}

fn range(path: &str, r: [f64; 2], lo: f64, hi: f64) -> Result<(), ScenarioError> {
    if !(r[0].is_finite() && r[1].is_finite()) || r[0] >= r[1] {
        return Err(invalid(
            path,
            format!("must be [low, high] with low < high, is {r:?}"),
        ));
    }
    if r[0] < lo || r[1] > hi {
        return Err(invalid(
            path,
            format!("{r:?} lies outside the arena's [{lo}, {hi}]"),
        ));
    }
    Ok(())
}

impl Scenario {
    /// Checks every value; the error names the first impossible one.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        if self.name.trim().is_empty() {
            return Err(invalid("name", "must not be empty"));
        }
        positive("trial_seconds", self.trial_seconds)?;

        let a = &self.arena;
        positive("arena.length", a.length)?;
        positive("arena.width", a.width)?;
        positive("arena.side_wall_height", a.side_wall_height)?;
        positive("arena.side_wall_thickness", a.side_wall_thickness)?;
        let mut last_x = f64::NEG_INFINITY;
        for (i, w) in a.walls.iter().enumerate() {
            let p = |k: &str| format!("arena.walls[{i}].{k}");
            positive(&p("thickness"), w.thickness)?;
            positive(&p("height"), w.height)?;
            if !w.x.is_finite()
                || w.x - w.thickness / 2.0 <= 0.0
                || w.x + w.thickness / 2.0 >= a.length
            {
                return Err(invalid(
                    p("x"),
                    format!(
                        "wall at x = {} with thickness {} lies outside the arena (0, {})",
                        w.x, w.thickness, a.length
                    ),
                ));
            }
            if w.x <= last_x {
                return Err(invalid(p("x"), "walls must be listed west to east"));
            }
            last_x = w.x;
            let span = w.span.unwrap_or([0.0, a.width]);
            range(&p("span"), span, 0.0, a.width)?;
            let mut gap_end = span[0];
            for (j, g) in w.gaps.iter().enumerate() {
                let gp = format!("arena.walls[{i}].gaps[{j}]");
                range(&gp, *g, span[0], span[1])?;
                if g[0] < gap_end {
                    return Err(invalid(
                        gp,
                        "gaps must be listed south to north without overlap",
                    ));
                }
                gap_end = g[1];
            }
            if w.kind == WallKind::High && w.height <= self.robot.diameter {
                return Err(invalid(
                    p("height"),
                    "a high wall must be taller than a robot",
                ));
            }
            if let Some(h) = w.gap_height {
                if w.gaps.is_empty() {
                    return Err(invalid(p("gap_height"), "the wall has no gaps"));
                }
                if !(h.is_finite() && h > self.robot.diameter && h < w.height) {
                    return Err(invalid(
                        p("gap_height"),
                        format!(
                            "must lie between a robot's height ({}) and the wall's ({}), is {h}",
                            self.robot.diameter, w.height
                        ),
                    ));
                }
            }
        }

        let r = &self.robot;
        positive("robot.diameter", r.diameter)?;
        positive("robot.mass", r.mass)?;
        positive("robot.wheel_radius", r.wheel_radius)?;
        positive("robot.wheel_track", r.wheel_track)?;
        positive("robot.wheel_mass", r.wheel_mass)?;
        positive("robot.max_speed", r.max_speed)?;
        positive("robot.ir_range", r.ir_range)?;
        if !(r.odometry_scale.is_finite() && (0.5..=2.0).contains(&r.odometry_scale)) {
            return Err(invalid(
                "robot.odometry_scale",
                "encoders read between 0.5 and 2 times the distance travelled",
            ));
        }
        let radius = r.diameter / 2.0;
        if 2.0 * r.wheel_mass >= r.mass {
            return Err(invalid(
                "robot.wheel_mass",
                "the two wheels must weigh less than the whole robot",
            ));
        }
        if r.wheel_radius >= radius {
            return Err(invalid(
                "robot.wheel_radius",
                "wheels must be smaller than the shell",
            ));
        }
        if r.wheel_track >= r.diameter {
            return Err(invalid(
                "robot.wheel_track",
                "wheels must sit within the shell's width",
            ));
        }
        if r.centre_of_mass.iter().map(|c| c * c).sum::<f64>().sqrt() >= radius {
            return Err(invalid("robot.centre_of_mass", "must lie inside the shell"));
        }
        if r.ir_angles_deg.is_empty() {
            return Err(invalid("robot.ir_angles_deg", "needs at least one ray"));
        }
        for (i, deg) in r.ir_angles_deg.iter().enumerate() {
            if !deg.is_finite() || deg.abs() > 90.0 {
                return Err(invalid(
                    format!("robot.ir_angles_deg[{i}]"),
                    "a forward ray points within 90 degrees of ahead",
                ));
            }
        }
        for (key, c) in [
            ("robot.front_connector", r.front_connector),
            ("robot.rear_connector", r.rear_connector),
        ] {
            if c.iter().any(|v| !v.is_finite())
                || c.iter().map(|v| v * v).sum::<f64>().sqrt() > radius * 1.5
            {
                return Err(invalid(key, "must lie on or near the shell"));
            }
        }

        let s = &self.start;
        if s.robots == 0 {
            return Err(invalid("start.robots", "must be at least 1"));
        }
        range("start.x", s.x, 0.0, a.length)?;
        range("start.y", s.y, 0.0, a.width)?;
        positive("start.spacing", s.spacing)?;
        if s.spacing < r.diameter {
            return Err(invalid(
                "start.spacing",
                "robots would overlap: spacing is less than a robot's diameter",
            ));
        }
        let capacity = self.start_capacity();
        if capacity < s.robots {
            return Err(invalid(
                "start.robots",
                format!(
                    "{} robots do not fit in the start area, which holds {capacity} at spacing {}",
                    s.robots, s.spacing
                ),
            ));
        }
        if let Some(w) = a.walls.iter().find(|w| {
            w.x - w.thickness / 2.0 - radius < s.x[1] && w.x + w.thickness / 2.0 + radius > s.x[0]
        }) {
            return Err(invalid(
                "start.x",
                format!("the start area overlaps the wall at x = {}", w.x),
            ));
        }

        let p = &self.physics;
        positive("physics.control_step", p.control_step)?;
        if p.substeps == 0 {
            return Err(invalid("physics.substeps", "must be at least 1"));
        }
        if p.solver_iterations == 0 {
            return Err(invalid("physics.solver_iterations", "must be at least 1"));
        }
        if p.pgs_iterations == 0 {
            return Err(invalid("physics.pgs_iterations", "must be at least 1"));
        }
        non_negative("physics.gravity", p.gravity)?;
        non_negative("physics.ground_friction", p.ground_friction)?;
        non_negative("physics.robot_friction", p.robot_friction)?;
        fraction("physics.restitution", p.restitution, false)?;
        positive("physics.wheel_motor_factor", p.wheel_motor_factor)?;
        positive("physics.length_unit", p.length_unit)?;
        positive("physics.static_contact_hz", p.static_contact_hz)?;
        non_negative("physics.soft_ccd_prediction", p.soft_ccd_prediction)?;
        non_negative("physics.shell_pitch_damping", p.shell_pitch_damping)?;
        non_negative("physics.contact_wheel_lag", p.contact_wheel_lag)?;
        positive("physics.contact_turn_scale", p.contact_turn_scale)?;
        non_negative("physics.contact_wheel_friction", p.contact_wheel_friction)?;
        fraction("physics.flat_noise", p.flat_noise, true)?;
        if self.trial_seconds < p.control_step {
            return Err(invalid("trial_seconds", "shorter than one control step"));
        }
        // Possible values that no trial could work with.
        if !(1e-4..=0.5).contains(&p.control_step) {
            return Err(invalid(
                "physics.control_step",
                format!(
                    "{} s is outside 0.1 ms to 0.5 s: shorter steps make one simulated second take minutes, longer ones let robots pass through walls",
                    p.control_step
                ),
            ));
        }
        let steps = self.trial_seconds / p.control_step;
        if steps > 1e8 {
            return Err(invalid(
                "trial_seconds",
                format!("{steps:.3e} control steps in one trial; at most 100 million"),
            ));
        }

        let ph = &self.pheromone;
        positive("pheromone.cell", ph.cell)?;
        if ph.cell > a.width {
            return Err(invalid("pheromone.cell", "a cell wider than the arena"));
        }
        let cells = (a.length / ph.cell).ceil() * (a.width / ph.cell).ceil();
        if cells > 5e7 {
            return Err(invalid(
                "pheromone.cell",
                format!(
                    "the grid would hold {cells:.3e} cells, more than the 50 million memory allows"
                ),
            ));
        }
        non_negative("pheromone.deposit", ph.deposit)?;
        fraction("pheromone.evaporation_keep", ph.evaporation_keep, false)?;
        fraction("pheromone.diffusion", ph.diffusion, false)?;

        positive("radio.range", self.radio.range)?;
        fraction("radio.loss", self.radio.loss, false)?;
        if !self.radio.tx_power_dbm.is_finite() {
            return Err(invalid("radio.tx_power_dbm", "must be a number"));
        }
        positive("radio.path_loss_exponent", self.radio.path_loss_exponent)?;

        positive("checkpoints.spacing", self.checkpoints.spacing)?;
        positive("checkpoints.radius", self.checkpoints.radius)?;

        let w = &self.swarm;
        positive("swarm.avoid_distance", w.avoid_distance)?;
        if w.avoid_distance > r.ir_range {
            return Err(invalid(
                "swarm.avoid_distance",
                "beyond what the IR rays can see (robot.ir_range)",
            ));
        }
        non_negative("swarm.avoid_hold", w.avoid_hold)?;
        if !(w.cruise.is_finite() && w.cruise > 0.0 && w.cruise <= 1.0) {
            return Err(invalid(
                "swarm.cruise",
                format!("must be in (0, 1], is {}", w.cruise),
            ));
        }
        non_negative("swarm.follow_contrast", w.follow_contrast)?;
        non_negative("swarm.follow_gain", w.follow_gain)?;
        positive("swarm.walk_turn_interval", w.walk_turn_interval)?;
        non_negative("swarm.walk_turn_max", w.walk_turn_max)?;

        let d = &self.docking;
        positive("docking.reply_window", d.reply_window)?;
        if d.request_attempts == 0 {
            return Err(invalid("docking.request_attempts", "must be at least 1"));
        }
        positive("docking.guide_interval", d.guide_interval)?;
        positive("docking.silence_timeout", d.silence_timeout)?;
        positive("docking.dock_timeout", d.dock_timeout)?;
        non_negative("docking.lead_out", d.lead_out)?;
        positive("docking.standoff", d.standoff)?;
        positive(
            "docking.chain_broadcast_interval",
            d.chain_broadcast_interval,
        )?;
        positive("docking.chain_memory", d.chain_memory)?;
        positive("docking.capture_distance", d.capture_distance)?;
        if !(d.capture_angle_deg.is_finite()
            && d.capture_angle_deg > 0.0
            && d.capture_angle_deg < 90.0)
        {
            return Err(invalid(
                "docking.capture_angle_deg",
                "must be between 0 and 90 degrees",
            ));
        }
        if d.silence_timeout <= d.guide_interval {
            return Err(invalid(
                "docking.silence_timeout",
                "must be longer than docking.guide_interval",
            ));
        }

        let g = &self.snakebot;
        for (key, v) in [
            ("snakebot.amplitude", g.amplitude),
            ("snakebot.amplitude_origin", g.amplitude_origin),
            ("snakebot.frequency", g.frequency),
            ("snakebot.phase", g.phase),
        ] {
            if !v.is_finite() {
                return Err(invalid(key, "must be a number"));
            }
        }
        positive("snakebot.pitch_limit", g.pitch_limit)?;
        if g.pitch_limit > std::f64::consts::PI {
            return Err(invalid(
                "snakebot.pitch_limit",
                "beyond pi the modules would fold through each other",
            ));
        }
        if !(g.wheel_speed.is_finite() && g.wheel_speed.abs() <= self.robot.max_speed) {
            return Err(invalid(
                "snakebot.wheel_speed",
                "must be within robot.max_speed",
            ));
        }
        non_negative("snakebot.steer_gain", g.steer_gain)?;

        let h = &self.hormone;
        if !(h.decay.is_finite() && h.decay > 0.0 && h.decay < 1.0) {
            return Err(invalid(
                "hormone.decay",
                format!("must be between 0 and 1, is {}", h.decay),
            ));
        }
        positive("hormone.threshold", h.threshold)?;
        positive("hormone.update_interval", h.update_interval)?;
        if !matches!(h.initial_state, 0 | 2) {
            return Err(invalid(
                "hormone.initial_state",
                "robots start swarming: 0 or 2",
            ));
        }
        non_negative("hormone.pheromone_ceiling", h.pheromone_ceiling)?;
        non_negative("hormone.request_ceiling", h.request_ceiling)?;
        positive("snakebot.motor_stiffness", g.motor_stiffness)?;
        non_negative("snakebot.motor_damping", g.motor_damping)?;
        positive("snakebot.motor_max_torque", g.motor_max_torque)?;
        Ok(())
    }

    /// How many robots the start area holds on a square grid of `start.spacing`.
    pub fn start_capacity(&self) -> usize {
        let s = &self.start;
        let radius = self.robot.diameter / 2.0;
        let fit = |lo: f64, hi: f64| {
            let free = hi - lo - 2.0 * radius;
            if free < 0.0 {
                0
            } else {
                (free / s.spacing).floor() as usize + 1
            }
        };
        fit(s.x[0], s.x[1]) * fit(s.y[0], s.y[1])
    }
}

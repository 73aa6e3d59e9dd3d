//! The waiting robot (§3.3): the head, or later the tail, that asks for dockers,
//! picks the closest that answers, guides it in and welcomes it with its ID; or,
//! when nobody answers, starts the Snakebot.

use super::*;

impl Docking {
    pub(super) fn request(&mut self, time: f64) -> Wait {
        self.request_attempt(time, 1)
    }

    pub(super) fn request_attempt(&mut self, time: f64, attempt: usize) -> Wait {
        let chain = self.chain.unwrap_or(self.me);
        self.queue(
            None,
            Message::DockRequest {
                chain,
                size: self.chain_size,
            },
        );
        let until = time + self.params.spec.reply_window;
        Wait {
            stage: WaitStage::Requesting { until, attempt },
            candidates: Vec::new(),
        }
    }

    pub(super) fn step_waiting(
        &mut self,
        p: &Perception,
        a: &mut Actuation,
        mut w: Wait,
    ) -> (Role, Option<DockingEvent>) {
        let chain = self.chain.unwrap_or(self.me);
        hold_still(a, !self.is_head());
        let docker = match w.stage {
            WaitStage::Guiding { docker, .. } => Some(docker),
            _ => None,
        };
        for r in p.inbox.iter().filter(|r| r.addressed) {
            match r.message {
                Message::DockReply { chain: c }
                    if c == chain
                        && !self.shunned.iter().any(|s| s.0 == r.from && s.1 > p.time) =>
                {
                    let known = w.candidates.iter().any(|c| c.0 == r.from);
                    add_candidate(&mut w.candidates, r.from, r.strength_dbm);
                    if let WaitStage::Guiding { docker, heard, .. } = &mut w.stage {
                        if *docker == r.from {
                            *heard = p.time;
                        } else if !known {
                            // A late replier is released at once like the others
                            // not chosen, and kept as a fallback.
                            self.queue(Some(r.from), Message::Release { chain });
                        }
                    }
                }
                Message::Release { chain: c } if c == chain && Some(r.from) == docker => {
                    w.candidates.retain(|c| c.0 != r.from);
                    return (Role::Waiting(self.choose_docker(p.time, w)), None);
                }
                _ => {}
            }
        }
        match w.stage {
            WaitStage::Facing { lead_out } => {
                let error = wrap_angle(0.0 - p.heading);
                if error.abs() < 2f64.to_radians() {
                    w = if lead_out {
                        let until = p.time + self.params.spec.lead_out;
                        Wait {
                            stage: WaitStage::LeadingOut { until },
                            ..w
                        }
                    } else {
                        self.request(p.time)
                    };
                } else {
                    let turn = (4.0 * error).clamp(-2.0, 2.0);
                    set_wheels(a, &self.params, 0.0, turn);
                }
                (Role::Waiting(w), None)
            }
            WaitStage::LeadingOut { until } => {
                // A way east that is blocked is where the Snakebot is needed: the
                // chain grows there, where the swarm has piled up.
                if p.time >= until || self.blocked_ahead(p) {
                    w.stage = WaitStage::Facing { lead_out: false };
                } else {
                    // Turn away from the nearer side that an IR ray sees; with
                    // nothing seen, head east.
                    let (left, right) = ir_closeness(
                        p.ir.rays(),
                        &self.params.ir_angles,
                        self.params.avoid_distance,
                    );
                    if left + right > 0.0 {
                        let turn = if left > right { -2.0 } else { 2.0 };
                        set_wheels(a, &self.params, 0.0, turn);
                    } else {
                        let error = wrap_angle(0.0 - p.heading);
                        set_wheels(a, &self.params, self.params.max_speed, 4.0 * error);
                    }
                }
                (Role::Waiting(w), None)
            }
            WaitStage::Requesting { until, attempt } if p.time >= until => {
                self.requests_ended(p, w, attempt)
            }
            WaitStage::Requesting { .. } => (Role::Waiting(w), None),
            WaitStage::Guiding {
                docker,
                since,
                heard,
                next_guide,
            } => {
                if p.rear_docked {
                    return self.welcome(p, docker);
                }
                let silent = p.time - heard > self.params.spec.silence_timeout;
                let slow = p.time - since > self.params.spec.dock_timeout;
                if silent || slow {
                    self.queue(Some(docker), Message::Release { chain });
                    w.candidates.retain(|c| c.0 != docker);
                    self.shunned.retain(|s| s.1 > p.time);
                    self.shunned
                        .push((docker, p.time + self.params.spec.dock_timeout));
                    self.failed_dockers += 1;
                    if self.failed_dockers >= self.params.spec.request_attempts {
                        let nobody = Wait {
                            candidates: Vec::new(),
                            ..w
                        };
                        return self.requests_ended(p, nobody, self.params.spec.request_attempts);
                    }
                    return (Role::Waiting(self.choose_docker(p.time, w)), None);
                }
                if p.time >= next_guide {
                    self.queue(
                        Some(docker),
                        Message::Guide {
                            chain,
                            heading: p.heading,
                        },
                    );
                    let next_guide = p.time + self.params.spec.guide_interval;
                    w.stage = WaitStage::Guiding {
                        docker,
                        since,
                        heard,
                        next_guide,
                    };
                }
                (Role::Waiting(w), None)
            }
        }
    }

    /// Whether, facing east, both central IR rays see something close: a wall
    /// across the way rather than a robot or a corner to one side.
    pub(super) fn blocked_ahead(&self, p: &Perception) -> bool {
        let facing_east = wrap_angle(p.heading).abs() < 0.35;
        let mut central = self
            .params
            .ir_angles
            .iter()
            .zip(p.ir.rays())
            .filter(|(angle, _)| angle.abs() < 0.35);
        facing_east && central.all(|(_, d)| d.is_some_and(|d| d < self.params.avoid_distance))
    }

    /// The reply window closed: guide the closest replier, or, with nobody, ask
    /// again, and after the last attempt give up (a lone head) or start the
    /// Snakebot (a tail).
    pub(super) fn requests_ended(
        &mut self,
        p: &Perception,
        w: Wait,
        attempt: usize,
    ) -> (Role, Option<DockingEvent>) {
        if !w.candidates.is_empty() {
            let chain = self.chain.unwrap_or(self.me);
            let chosen = strongest(&w.candidates);
            for &(other, _) in w.candidates.iter().filter(|c| Some(c.0) != chosen) {
                self.queue(Some(other), Message::Release { chain });
            }
            return (Role::Waiting(self.choose_docker(p.time, w)), None);
        }
        if attempt < self.params.spec.request_attempts {
            return (
                Role::Waiting(self.request_attempt(p.time, attempt + 1)),
                None,
            );
        }
        if self.chain_size <= 1 {
            self.chain = None;
            self.module_id = None;
            self.chain_size = 0;
            return (Role::Idle, Some(DockingEvent::GaveUp));
        }
        let (chain, id, size) = (
            self.chain.unwrap_or(self.me),
            self.module_id.unwrap_or(0),
            self.chain_size,
        );
        self.queue(
            None,
            Message::Start {
                chain,
                size,
                t0: p.time,
            },
        );
        let gait = Gait::new(self.params.gait.clone(), id, size, p.time, 0.0);
        (
            Role::Snakebot(gait),
            Some(DockingEvent::Started { chain, id, size }),
        )
    }

    /// Guides the strongest remaining candidate, or asks again when none is left.
    pub(super) fn choose_docker(&mut self, time: f64, w: Wait) -> Wait {
        let Some(docker) = strongest(&w.candidates) else {
            return self.request(time);
        };
        // The first guide goes out at once (next_guide = now).
        let stage = WaitStage::Guiding {
            docker,
            since: time,
            heard: time,
            next_guide: time,
        };
        Wait {
            stage,
            candidates: w.candidates,
        }
    }

    pub(super) fn welcome(
        &mut self,
        p: &Perception,
        docker: RobotId,
    ) -> (Role, Option<DockingEvent>) {
        // The other candidates were released when the docker was chosen.
        let chain = self.chain.unwrap_or(self.me);
        let id = self.module_id.unwrap_or(0) + 1;
        self.chain_size = self.chain_size.max(id + 1);
        self.queue(Some(docker), Message::Welcome { chain, id });
        let welcoming = Welcoming {
            docker,
            id,
            next: p.time + self.params.spec.guide_interval,
        };
        (
            Role::Passive {
                welcoming: Some(welcoming),
            },
            Some(DockingEvent::Recruited { id }),
        )
    }
}

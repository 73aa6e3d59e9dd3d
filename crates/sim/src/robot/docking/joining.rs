//! The robot that joins (§3.3): it answers a request, and once chosen, drives
//! behind the waiting robot and docks to it.

use super::*;

impl Docking {
    pub(super) fn step_available(&mut self, p: &Perception) -> (Role, Option<DockingEvent>) {
        // A guide straight away (a waiting robot that falls back on an earlier
        // replier) is as good as being chosen after an answer.
        if let Some((waiter, chain, heading)) = guide_in(p.inbox, None) {
            return self.engage(p, waiter, chain, heading);
        }
        let request = p.inbox.iter().find_map(|r| match r.message {
            Message::DockRequest { chain, .. }
                if !r.addressed
                    && !self
                        .given_up_by
                        .iter()
                        .any(|g| g.0 == chain && g.1 > p.time) =>
            {
                Some((r.from, chain))
            }
            _ => None,
        });
        match request {
            Some((waiter, chain)) => {
                self.queue(Some(waiter), Message::DockReply { chain });
                (
                    Role::Answered {
                        chain,
                        waiter,
                        since: p.time,
                    },
                    None,
                )
            }
            None => (Role::Available, None),
        }
    }

    pub(super) fn step_answered(
        &mut self,
        p: &Perception,
        chain: RobotId,
        waiter: RobotId,
        since: f64,
    ) -> (Role, Option<DockingEvent>) {
        self.turn_away_other_guides(p, waiter);
        if let Some((_, chain, heading)) = guide_in(p.inbox, Some(waiter)) {
            return self.engage(p, waiter, chain, heading);
        }
        let released = released_by(p.inbox, waiter);
        let forgotten =
            p.time - since > self.params.spec.reply_window + self.params.spec.silence_timeout;
        if released || forgotten {
            return (Role::Available, Some(DockingEvent::Disengaged { chain }));
        }
        (
            Role::Answered {
                chain,
                waiter,
                since,
            },
            None,
        )
    }

    /// A robot engaged with one waiting robot tells any other that guides it that it
    /// is not coming, so that one picks another docker at once.
    pub(super) fn turn_away_other_guides(&mut self, p: &Perception, waiter: RobotId) {
        for r in p.inbox {
            if let Message::Guide { chain, .. } = r.message
                && r.addressed
                && r.from != waiter
            {
                self.queue(Some(r.from), Message::Release { chain });
            }
        }
    }

    pub(super) fn engage(
        &mut self,
        p: &Perception,
        waiter: RobotId,
        chain: RobotId,
        heading: f64,
    ) -> (Role, Option<DockingEvent>) {
        let mut ap = Approach::new(chain, waiter, heading, p.time);
        if let Some(h) = self.requests.get(&waiter).filter(|h| h.chain == chain) {
            ap.chain_size = h.size;
            ap.samples.add(h.at, h.range);
        }
        if let Some(r) = p.inbox.iter().find(|r| r.from == waiter) {
            ap.samples.add(p.odometry.into(), self.range(r));
        }
        self.queue(Some(waiter), Message::DockReply { chain });
        (
            Role::Approaching(Box::new(ap)),
            Some(DockingEvent::Engaged { chain }),
        )
    }

    pub(super) fn step_approaching(
        &mut self,
        p: &Perception,
        a: &mut Actuation,
        mut ap: Box<Approach>,
    ) -> (Role, Option<DockingEvent>) {
        let (chain, waiter) = (ap.chain, ap.waiter);
        self.turn_away_other_guides(p, waiter);
        for r in p.inbox.iter().filter(|r| r.from == waiter) {
            ap.heard = p.time;
            ap.samples.add(p.odometry.into(), self.range(r));
            ap.last_range = Some(self.range(r));
            match r.message {
                Message::Guide { heading, .. } => ap.heading = heading,
                Message::Release { .. } if r.addressed => {
                    self.given_up_by.retain(|g| g.1 > p.time);
                    let until = p.time + self.params.spec.dock_timeout;
                    self.given_up_by.push((chain, until));
                    return (Role::Available, Some(DockingEvent::Disengaged { chain }));
                }
                Message::Welcome { chain, id } if r.addressed && p.front_docked => {
                    return self.join(p, a, chain, id);
                }
                _ => {}
            }
        }
        let silent = p.time - ap.heard > self.params.spec.silence_timeout;
        let unwelcomed = ap
            .docked_since
            .is_some_and(|t| p.time - t > self.params.spec.silence_timeout);
        if silent || unwelcomed {
            self.queue(Some(waiter), Message::Release { chain });
            return (Role::Available, Some(DockingEvent::Disengaged { chain }));
        }
        if p.time >= ap.next_keepalive {
            self.queue(Some(waiter), Message::DockReply { chain });
            ap.next_keepalive = p.time + self.params.spec.guide_interval;
        }
        ap.drive(&self.params, p, a);
        (Role::Approaching(ap), None)
    }

    /// Welcomed after a dock: this robot is now the tail and asks for the next one.
    pub(super) fn join(
        &mut self,
        p: &Perception,
        a: &mut Actuation,
        chain: RobotId,
        id: usize,
    ) -> (Role, Option<DockingEvent>) {
        self.chain = Some(chain);
        self.module_id = Some(id);
        self.chain_size = id + 1;
        self.failed_dockers = 0;
        let wait = self.request(p.time);
        hold_still(a, true);
        (
            Role::Waiting(wait),
            Some(DockingEvent::Docked { chain, id }),
        )
    }
}

//! Evolution over MPI ranks, with the `mpi` feature (docs/cluster.md).
//!
//! Rank 0 runs the command: the GP, the progress lines and every file. Every other
//! rank waits for trials, runs them one at a time, and sends back their
//! evaluations. Rank 0 hands out a trial whenever a rank is free, since a trial
//! that builds Snakebots costs several times one that only swarms, and files each
//! answer under the trial it was sent for. Each trial's seed is fixed before it is
//! sent, so a run gives the same logbook, genomes and checkpoints for any number
//! of ranks, and as one process.
//!
//! Several evolutions can share the ranks ([`Cluster::share`]): each steps on a
//! thread of its own, and rank 0 serves the trials of all of them from one queue,
//! so ranks left idle at the end of one run's generation take another run's
//! trials. `experiment evolve` runs its evolutions so.
//!
//! Nothing waits forever: a panic on any rank and an error on rank 0 end the whole
//! job with `MPI_Abort`, and rank 0 ends it when a rank has held one trial longer
//! than `--rank-timeout`. A rank that dies is noticed by the launcher, which ends
//! the job; the last checkpoint is always whole, since it is written to a
//! temporary file and renamed.
//!
//! Without the feature this module offers the same names, with types that cannot
//! be made, so the rest of the command line needs no `cfg` of its own.

#[cfg(feature = "mpi")]
pub use with_mpi::*;
#[cfg(not(feature = "mpi"))]
pub use without_mpi::*;

/// How long one trial took on the rank that ran it: what load balance is judged
/// and modelled from (`cluster_trials.csv`, docs/cluster.md).
#[derive(Clone, Copy, Debug)]
pub struct TrialTime {
    /// The rank that ran it.
    pub rank: i32,
    /// Wall-clock seconds of the trial itself, without messages.
    pub seconds: f64,
}

#[cfg(not(feature = "mpi"))]
mod without_mpi {
    use anyhow::Result;
    use snakeswarm_gp::{Evaluation, Evaluator, Job};

    use super::TrialTime;
    use crate::evolve::TrialSetup;

    /// The MPI job this process belongs to; without the `mpi` feature there is none.
    pub enum Cluster {}

    impl Cluster {
        /// Runs `work` on each item with the ranks shared among them.
        pub fn share<T: Send, R: Send>(
            &self,
            _items: Vec<T>,
            _work: impl Fn(T, &Remote) -> Result<R> + Sync,
        ) -> Result<Vec<R>> {
            match *self {}
        }
    }

    /// One evolution's way to the ranks; without the `mpi` feature there is none.
    pub enum Remote {}

    impl Remote {
        /// Tells the ranks what this evolution's trials are.
        pub fn set_up(&self, _setup: &TrialSetup) -> Result<()> {
            match *self {}
        }

        /// The trials answered since the last call.
        pub fn take_trial_times(&self) -> Vec<TrialTime> {
            match *self {}
        }
    }

    impl Evaluator for Remote {
        fn evaluate(&self, _: &[Job<'_>], _: &(dyn Fn(usize) + Sync)) -> Vec<Evaluation> {
            match *self {}
        }
    }
}

#[cfg(feature = "mpi")]
mod with_mpi {
    use std::cell::RefCell;
    use std::collections::{HashMap, VecDeque};
    use std::sync::mpsc::{self, Receiver, Sender, TryRecvError};
    use std::thread::sleep;
    use std::time::{Duration, Instant};

    use anyhow::{Context, Result, bail};
    use mpi::Tag;
    use mpi::environment::Universe;
    use mpi::point_to_point::MatchedReceiveVec;
    use mpi::request::{Request, StaticScope};
    use mpi::topology::SimpleCommunicator;
    use mpi::traits::{Communicator, Destination, Source};
    use snakeswarm_gp::{Evaluation, Evaluator, Fitness, Genome, Job};

    use super::TrialTime;
    use crate::evolve::{TrialFitness, TrialSetup};

    /// What one evolution's trials are: its number and its [`TrialSetup`].
    const SETUP: Tag = 1;
    /// One trial: the evolution, its index in the batch, its seed and the genome.
    const JOB: Tag = 2;
    /// A trial's evaluation, with the evolution and index it was sent under.
    const RESULT: Tag = 3;
    /// The command is done: the rank leaves its loop and finalises MPI.
    const STOP: Tag = 4;

    /// How often an idle rank looks for a message, at first and at most. A rank
    /// that sleeps between looks leaves its core to a rank that works (Open MPI's
    /// own blocking receive spins on a core). Waking at most 1 ms apart costs a
    /// trial about 1 to 4 ms of latency (docs/cluster.md): nothing beside a 3D
    /// trial's seconds; a 5 ms cap cost 16 ms a trial.
    const FIRST_LOOK: Duration = Duration::from_micros(50);
    const LAST_LOOK: Duration = Duration::from_millis(1);

    /// The MPI job this process belongs to, when it was started by an MPI launcher
    /// with two or more ranks.
    pub struct Cluster {
        // Dropping the universe finalises MPI.
        _universe: Universe,
        world: SimpleCommunicator,
        timeout: Duration,
    }

    impl Cluster {
        /// Joins the MPI job that started this process. `None` when no MPI launcher
        /// (mpirun, srun) started it, or it started one rank only: the command then
        /// runs as it would without the feature.
        pub fn join(timeout_s: f64) -> Result<Option<Cluster>> {
            if !(timeout_s.is_finite() && timeout_s > 0.0) {
                bail!("--rank-timeout must be a positive number of seconds, not {timeout_s}");
            }
            let launched = ["OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"]
                .iter()
                .any(|v| std::env::var_os(v).is_some());
            if !launched {
                return Ok(None);
            }
            let universe = mpi::initialize().context("MPI was already initialised")?;
            let world = universe.world();
            if world.size() < 2 {
                return Ok(None);
            }
            // A panic on one rank would leave the others waiting for it forever.
            let report = std::panic::take_hook();
            std::panic::set_hook(Box::new(move |info| {
                report(info);
                // SAFETY: MPI is initialised, and MPI_Abort may be called from any
                // thread of the process; it does not return.
                unsafe {
                    mpi::ffi::MPI_Abort(mpi::ffi::RSMPI_COMM_WORLD, 101);
                }
            }));
            Ok(Some(Cluster {
                _universe: universe,
                world,
                timeout: Duration::from_secs_f64(timeout_s),
            }))
        }

        /// Whether this is rank 0, the rank that runs the command.
        pub fn is_root(&self) -> bool {
            self.world.rank() == 0
        }

        /// Ends every rank of the job with `code`.
        pub fn abort(&self, code: i32) -> ! {
            self.world.abort(code)
        }

        /// Says why rank 0 cannot go on, and ends the job: an evaluator has no way
        /// to return an error, and a run must not go on without a trial.
        fn fail(&self, why: &str) -> ! {
            eprintln!("error: {why}; ending the MPI job");
            self.abort(3)
        }

        /// Tells every other rank that the command is done (rank 0).
        pub fn release(&self) {
            for rank in 1..self.world.size() {
                self.world
                    .process_at_rank(rank)
                    .send_with_tag(&[0u8][..], STOP);
            }
        }

        /// Runs `work` on each item, each on a thread of its own with a [`Remote`]
        /// to evaluate through, while this thread, the only one that speaks MPI,
        /// serves all their trials to the other ranks (rank 0). Results come back
        /// in the items' order.
        pub fn share<T: Send, R: Send>(
            &self,
            items: Vec<T>,
            work: impl Fn(T, &Remote) -> Result<R> + Sync,
        ) -> Result<Vec<R>> {
            let (to_root, requests) = mpsc::channel();
            let work = &work;
            std::thread::scope(|s| {
                let runs: Vec<_> = items
                    .into_iter()
                    .enumerate()
                    .map(|(run, item)| {
                        let to_root = to_root.clone();
                        s.spawn(move || {
                            let remote = Remote {
                                run,
                                to_root,
                                times: RefCell::default(),
                            };
                            work(item, &remote)
                        })
                    })
                    .collect();
                drop(to_root);
                self.serve_trials(requests);
                runs.into_iter()
                    .map(|r| {
                        r.join()
                            .unwrap_or_else(|_| self.fail("an evolution panicked"))
                    })
                    .collect()
            })
        }

        /// Rank 0's loop: takes in setups and batches from the evolutions, hands
        /// each free rank the oldest trial not yet sent, and returns each batch to
        /// its evolution once every trial of it is answered. Returns when every
        /// evolution has finished.
        fn serve_trials(&self, requests: Receiver<ToRoot>) {
            let world = &self.world;
            let mut queue: VecDeque<(usize, usize)> = VecDeque::new();
            let mut batches: HashMap<usize, Batch> = HashMap::new();
            let mut held: Vec<Option<Held>> = (0..world.size()).map(|_| None).collect();
            let mut open = true;
            let mut wait = FIRST_LOOK;
            loop {
                while open {
                    match requests.try_recv() {
                        Ok(ToRoot::Setup { run, bytes }) => self.send_setup(run, &bytes),
                        Ok(ToRoot::Batch { run, trials, reply }) => {
                            queue.extend((0..trials.len()).map(|index| (run, index)));
                            let results = vec![None; trials.len()];
                            batches.insert(
                                run,
                                Batch {
                                    trials,
                                    results,
                                    answered: 0,
                                    reply,
                                },
                            );
                        }
                        Err(TryRecvError::Empty) => break,
                        Err(TryRecvError::Disconnected) => open = false,
                    }
                }
                if !open && batches.is_empty() {
                    return;
                }
                for (rank, slot) in held.iter_mut().enumerate().skip(1) {
                    if slot.is_some() {
                        continue;
                    }
                    let Some((run, index)) = queue.pop_front() else {
                        break;
                    };
                    let bytes =
                        std::mem::take(&mut batches.get_mut(&run).expect("queued").trials[index]);
                    *slot = Some(Held::send(world, rank as i32, run, index, bytes));
                }
                match world.any_process().immediate_matched_probe_with_tag(RESULT) {
                    Some(message) => {
                        let (bytes, status) = message.matched_receive_vec::<u8>();
                        let rank = status.source_rank();
                        let answer =
                            serde_json::from_slice::<(usize, usize, Evaluation, f64)>(&bytes)
                                .unwrap_or_else(|e| {
                                    self.fail(&format!(
                                        "rank {rank} sent an unreadable answer: {e}"
                                    ))
                                });
                        let (run, index, evaluation, seconds) = answer;
                        match held[rank as usize].take() {
                            Some(h) if (h.run, h.index) == (run, index) => drop(h),
                            _ => self.fail(&format!(
                                "rank {rank} answered for trial {index} of evolution {run}, \
                                 which it was not given"
                            )),
                        }
                        let batch = batches.get_mut(&run).expect("held");
                        batch.results[index] = Some((evaluation, TrialTime { rank, seconds }));
                        batch.answered += 1;
                        // An evolution that has gone (its thread failed) is not waited for.
                        let _ = batch.reply.send(FromRoot::Answered(batch.answered));
                        if batch.answered == batch.results.len() {
                            let batch = batches.remove(&run).expect("present");
                            let _ = batch.reply.send(FromRoot::Done(
                                batch.results.into_iter().flatten().collect(),
                            ));
                        }
                        wait = FIRST_LOOK;
                    }
                    None => {
                        for (rank, slot) in held.iter().enumerate() {
                            if let Some(h) = slot
                                && h.since.elapsed() > self.timeout
                            {
                                self.fail(&format!(
                                    "rank {rank} has held trial {} of evolution {} for more than \
                                     {} s (--rank-timeout)",
                                    h.index,
                                    h.run,
                                    self.timeout.as_secs_f64()
                                ));
                            }
                        }
                        sleep(wait);
                        wait = (wait * 2).min(LAST_LOOK);
                    }
                }
            }
        }

        /// Tells every other rank what evolution `run`'s trials are (`bytes`, as
        /// [`Remote::set_up`] encoded them), waiting at most `--rank-timeout` for each
        /// to take it.
        fn send_setup(&self, run: usize, bytes: &[u8]) {
            let started = Instant::now();
            mpi::request::scope(|scope| {
                for rank in 1..self.world.size() {
                    let mut send = self
                        .world
                        .process_at_rank(rank)
                        .immediate_send_with_tag(scope, bytes, SETUP);
                    let mut wait = FIRST_LOOK;
                    while let Err(pending) = send.test() {
                        if started.elapsed() > self.timeout {
                            self.fail(&format!(
                                "rank {rank} has not taken evolution {run}'s setup in {} s \
                                 (--rank-timeout)",
                                self.timeout.as_secs_f64()
                            ));
                        }
                        send = pending;
                        sleep(wait);
                        wait = (wait * 2).min(LAST_LOOK);
                    }
                }
            });
        }

        /// Evaluates what rank 0 sends until it says stop (every other rank).
        pub fn serve(&self) -> Result<()> {
            let root = self.world.process_at_rank(0);
            let mut fitness: HashMap<usize, TrialFitness> = HashMap::new();
            loop {
                let mut wait = FIRST_LOOK;
                let message = loop {
                    if let Some(found) = root.immediate_matched_probe() {
                        break found;
                    }
                    sleep(wait);
                    wait = (wait * 2).min(LAST_LOOK);
                };
                let (bytes, status) = message.matched_receive_vec::<u8>();
                match status.tag() {
                    SETUP => {
                        let (run, setup): (usize, TrialSetup) = serde_json::from_slice(&bytes)
                            .context("rank 0 sent a setup this rank cannot read")?;
                        fitness.insert(run, setup.into_fitness());
                    }
                    JOB => {
                        let (run, index, seed, genome): (usize, usize, u64, Genome) =
                            serde_json::from_slice(&bytes)
                                .context("rank 0 sent a trial this rank cannot read")?;
                        let fitness = fitness.get(&run).context("a trial before its setup")?;
                        let started = Instant::now();
                        let evaluation = fitness.evaluate(&genome, seed).sanitized();
                        let seconds = started.elapsed().as_secs_f64();
                        let answer = serde_json::to_vec(&(run, index, evaluation, seconds))?;
                        root.send_with_tag(&answer[..], RESULT);
                    }
                    STOP => return Ok(()),
                    tag => bail!("rank 0 sent a message with the unknown tag {tag}"),
                }
            }
        }
    }

    /// What an evolution's thread asks of rank 0's serving thread.
    enum ToRoot {
        Setup {
            run: usize,
            bytes: Vec<u8>,
        },
        Batch {
            run: usize,
            /// Each trial, encoded as the ranks read it.
            trials: Vec<Vec<u8>>,
            reply: Sender<FromRoot>,
        },
    }

    /// What the serving thread tells an evolution about its batch.
    enum FromRoot {
        /// This many trials of the batch are answered.
        Answered(usize),
        /// All are: the evaluations and times, in trial order.
        Done(Vec<(Evaluation, TrialTime)>),
    }

    /// One batch being served: the trials not yet sent and the answers so far.
    struct Batch {
        trials: Vec<Vec<u8>>,
        results: Vec<Option<(Evaluation, TrialTime)>>,
        answered: usize,
        reply: Sender<FromRoot>,
    }

    /// A trial a rank holds: which, since when, and its send. Sends do not block:
    /// a genome over the eager limit waits for the rank to take it, and a rank that
    /// hangs must not hang rank 0 with it.
    struct Held {
        run: usize,
        index: usize,
        since: Instant,
        send: Option<Request<'static, [u8], StaticScope>>,
        buffer: *mut [u8],
    }

    impl Held {
        fn send(
            world: &SimpleCommunicator,
            rank: i32,
            run: usize,
            index: usize,
            bytes: Vec<u8>,
        ) -> Held {
            let buffer: &'static mut [u8] = Box::leak(bytes.into_boxed_slice());
            let pointer: *mut [u8] = buffer;
            let send =
                world
                    .process_at_rank(rank)
                    .immediate_send_with_tag(StaticScope, &*buffer, JOB);
            Held {
                run,
                index,
                since: Instant::now(),
                send: Some(send),
                buffer: pointer,
            }
        }
    }

    impl Drop for Held {
        // Dropped once its rank has answered, so the rank has the trial.
        fn drop(&mut self) {
            if let Some(send) = self.send.take() {
                send.wait();
            }
            // SAFETY: `buffer` came from `Box::leak` in `send`, and the only borrow
            // of it, the send request, has completed.
            drop(unsafe { Box::from_raw(self.buffer) });
        }
    }

    /// One evolution's way to the ranks: what it evaluates its generations with.
    pub struct Remote {
        run: usize,
        to_root: Sender<ToRoot>,
        times: RefCell<Vec<TrialTime>>,
    }

    impl Remote {
        /// Tells the ranks what this evolution's trials are.
        pub fn set_up(&self, setup: &TrialSetup) -> Result<()> {
            let bytes = serde_json::to_vec(&(self.run, setup))?;
            self.to_root
                .send(ToRoot::Setup {
                    run: self.run,
                    bytes,
                })
                .ok()
                .context("rank 0 has stopped serving trials")
        }

        /// The trials answered since the last call, in trial order.
        pub fn take_trial_times(&self) -> Vec<TrialTime> {
            self.times.take()
        }
    }

    impl Evaluator for Remote {
        fn evaluate(&self, jobs: &[Job<'_>], progress: &(dyn Fn(usize) + Sync)) -> Vec<Evaluation> {
            // A batch with no trial would never be answered.
            if jobs.is_empty() {
                return Vec::new();
            }
            let trials = jobs
                .iter()
                .enumerate()
                .map(|(index, job)| serde_json::to_vec(&(self.run, index, job.seed, job.genome)))
                .collect::<Result<Vec<_>, _>>()
                .expect("genomes encode as JSON");
            let (reply, answers) = mpsc::channel();
            let batch = ToRoot::Batch {
                run: self.run,
                trials,
                reply,
            };
            self.to_root
                .send(batch)
                .expect("rank 0 serves trials while evolutions run");
            loop {
                match answers.recv().expect("rank 0 answers every batch") {
                    FromRoot::Answered(n) => progress(n),
                    FromRoot::Done(results) => {
                        self.times
                            .borrow_mut()
                            .extend(results.iter().map(|(_, t)| *t));
                        return results.into_iter().map(|(e, _)| e).collect();
                    }
                }
            }
        }
    }
}

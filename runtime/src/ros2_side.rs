//! A process's ROS 2 side: one non-real-time thread that owns the process's ROS 2 node
//! (`/zulu/fsw`, `/zulu/plant`) for everything that is not control traffic: the monitoring
//! publishers (zulu_msgs telemetry / truth / health and the standard mirrors `/zulu/imu`,
//! `/zulu/nav/velocity_ned`, `/diagnostics`, `/clock`), fed by the loop through a bounded
//! lock-free queue ([`MonitorTap`]), and any inbound subscription, fed to the loop through a
//! lock-free queue of its own ([`Inbox`]). The loop never calls DDS for either.
//!
//! One node per process: when the bus itself is ROS 2 the side shares the bus node (a clone of
//! the handle, one DDS participant); on an iceoryx2 bus it opens the node itself. The API and
//! its use are in `docs/ros2.md` ("The ROS 2 side of a process").

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use zulu_bus::ros2::standard::{Clock, DiagnosticArray, Imu, Vector3Stamped};
use zulu_bus::ros2::{mirror, Ros2Config, Ros2Node, Ros2Publisher, Ros2Subscriber, RosType};
use zulu_bus::{BusError, BusRejects, Received, Topic};
use zulu_msgs::{FswTelemetry, Health, PlantTruth};

use super::monitor_tap::{MonitorTap, Outbound};
use super::{say, Role};
use crate::config::{self, ProcessTables, RunConfig, Transport};

/// The side thread sleeps this long when it found nothing to do (no sample queued, nothing
/// arrived): it bounds an inbound command's extra latency and the queue's fill time.
pub const SIDE_IDLE_SLEEP: Duration = Duration::from_millis(1);

/// How long the side keeps its node after the last sample, when it published any:
/// `ros2-client` offers no wait for acknowledgments, and RustDDS sends from its own event
/// thread, so a node dropped right after its last write can take that write (the final
/// "finished" heartbeat) with it; within this time a reader gets it, or asks for it again
/// (reliable heartbeat / NACK repair).
const SIDE_LINGER: Duration = Duration::from_millis(250);

/// Outbound samples published per round before inbound subscriptions are polled again.
const OUTBOUND_BATCH: usize = 256;

/// The ROS 2 node configuration of a process: node name from the role, domain and DDS
/// Security keystore from `[ros2]`.
pub fn ros2_node_config(cfg: &ProcessTables, role: Role) -> Ros2Config {
    let mut rc = Ros2Config::new(role.node_name());
    if cfg.ros2.domain_id >= 0 {
        rc = rc.with_domain_id(cfg.ros2.domain_id as u16);
    }
    if !cfg.ros2.keystore.is_empty() {
        rc = rc.with_keystore(&cfg.ros2.keystore);
    }
    rc
}

/// How much later than usual the launcher starts frame 0 of a real-time run: the time each
/// process's ROS 2 side may spend waiting for its monitoring topics' subscribers
/// (`[ros2] monitor_wait_s`), when the processes have a ROS 2 side.
pub fn monitor_start_delay_ns(run: &RunConfig, ros2: &config::Ros2Config) -> u64 {
    let has_side = run.transport == Transport::Ros2 || ros2.monitor;
    if has_side {
        (ros2.monitor_wait_s * 1e9) as u64
    } else {
        0
    }
}

/// One monitoring publisher and what it sent.
struct Outlet<M: RosType> {
    publisher: Ros2Publisher<M>,
    published: u64,
}

impl<M: RosType> Outlet<M> {
    fn open(node: &mut Ros2Node, topic: &'static str) -> Result<Self, BusError> {
        Ok(Self {
            publisher: node.ros_publisher(topic)?,
            published: 0,
        })
    }

    /// Publishes; a refused sample (full reliable window) is counted by the publisher.
    fn send(&mut self, msg: M) {
        if self.publisher.send(msg).is_ok() {
            self.published += 1;
        }
    }

    fn report(&self) -> OutletStats {
        OutletStats {
            topic: zulu_bus::ros2::topic_path(self.publisher.topic()),
            published: self.published,
            refused: self.publisher.dropped(),
        }
    }

    fn matched(&self) -> bool {
        self.publisher.matched_subscribers() > 0
    }
}

/// The monitoring publishers of one process (those of the other role are `None`).
struct Outlets {
    imu: Option<Outlet<Imu>>,
    velocity: Option<Outlet<Vector3Stamped>>,
    clock: Option<Outlet<Clock>>,
    truth: Option<Outlet<PlantTruth>>,
    telemetry: Option<Outlet<FswTelemetry>>,
    /// `/zulu/<node>/health`: only when the bus is not ROS 2 (on a ROS 2 bus the loop
    /// publishes its heartbeat itself: the peer reads it, it is control traffic).
    health: Option<Outlet<Health>>,
    diagnostics: Outlet<DiagnosticArray>,
}

impl Outlets {
    fn open(node: &mut Ros2Node, role: Role, bus_is_ros2: bool) -> Result<Self, BusError> {
        let plant = role == Role::Plant;
        let health_topic = match role {
            Role::Fsw => Topic::FswHealth,
            Role::Plant => Topic::PlantHealth,
        };
        Ok(Self {
            imu: plant.then(|| Outlet::open(node, "imu")).transpose()?,
            velocity: plant
                .then(|| Outlet::open(node, "nav/velocity_ned"))
                .transpose()?,
            clock: plant.then(|| Outlet::open(node, "/clock")).transpose()?,
            truth: plant
                .then(|| Outlet::open(node, Topic::PlantTruth.name()))
                .transpose()?,
            telemetry: (!plant)
                .then(|| Outlet::open(node, Topic::FswTelemetry.name()))
                .transpose()?,
            health: (!bus_is_ros2)
                .then(|| Outlet::open(node, health_topic.name()))
                .transpose()?,
            diagnostics: Outlet::open(node, "/diagnostics")?,
        })
    }

    fn publish(&mut self, sample: Outbound) {
        fn send<M: RosType>(outlet: &mut Option<Outlet<M>>, msg: impl FnOnce() -> M) {
            if let Some(o) = outlet {
                o.send(msg());
            }
        }
        match sample {
            Outbound::SensorMirrors(f) => {
                send(&mut self.imu, || mirror::imu_from_sensor_frame(&f));
                send(&mut self.velocity, || {
                    mirror::velocity_ned_from_sensor_frame(&f)
                });
            }
            Outbound::Clock(t) => send(&mut self.clock, || mirror::clock(t)),
            Outbound::Truth(t) => send(&mut self.truth, || t),
            Outbound::Telemetry(t) => send(&mut self.telemetry, || t),
            Outbound::Health(h) => {
                send(&mut self.health, || h);
                self.diagnostics.send(mirror::diagnostics_from_health(&h));
            }
        }
    }

    fn report(&self) -> Vec<OutletStats> {
        let mut v = Vec::new();
        let mut add = |s: Option<OutletStats>| v.extend(s);
        add(self.imu.as_ref().map(Outlet::report));
        add(self.velocity.as_ref().map(Outlet::report));
        add(self.clock.as_ref().map(Outlet::report));
        add(self.truth.as_ref().map(Outlet::report));
        add(self.telemetry.as_ref().map(Outlet::report));
        add(self.health.as_ref().map(Outlet::report));
        add(Some(self.diagnostics.report()));
        v
    }

    fn all_matched(&self) -> bool {
        let each = [
            self.imu.as_ref().map(Outlet::matched),
            self.velocity.as_ref().map(Outlet::matched),
            self.clock.as_ref().map(Outlet::matched),
            self.truth.as_ref().map(Outlet::matched),
            self.telemetry.as_ref().map(Outlet::matched),
            self.health.as_ref().map(Outlet::matched),
            Some(self.diagnostics.matched()),
        ];
        each.into_iter().flatten().all(|m| m)
    }
}

/// What one monitoring publisher did.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct OutletStats {
    /// Full ROS name (`/zulu/imu`, `/clock`).
    pub topic: String,
    pub published: u64,
    /// Refused by DDS (full reliable window; never waited for).
    pub refused: u64,
}

/// What one inbound subscription did.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct InboundStats {
    pub topic: String,
    /// Valid samples taken from DDS.
    pub received: u64,
    /// Of those, dropped because the loop's inbox was full.
    pub dropped: u64,
    /// DDS receive errors (each ends that round's poll of the subscription).
    pub errors: u64,
    /// Samples refused by the subscriber (malformed: not a message of the topic's type), by
    /// cause; `receive_failed` counts the `errors` again.
    pub rejected: BusRejects,
}

/// An inbound subscription's refusals, written by the side thread after each poll and read by
/// the loop (for its stats file) at any time: counters only, so relaxed atomics suffice.
#[derive(Debug, Default)]
struct SharedRejects {
    invalid_flag: AtomicU64,
    non_zero_padding: AtomicU64,
    cdr_truncated: AtomicU64,
    cdr_malformed: AtomicU64,
    cdr_encapsulation: AtomicU64,
    receive_failed: AtomicU64,
}

impl SharedRejects {
    fn store(&self, r: &BusRejects) {
        let set = |a: &AtomicU64, v: u64| a.store(v, Ordering::Relaxed);
        set(&self.invalid_flag, r.invalid_flag);
        set(&self.non_zero_padding, r.non_zero_padding);
        set(&self.cdr_truncated, r.cdr_truncated);
        set(&self.cdr_malformed, r.cdr_malformed);
        set(&self.cdr_encapsulation, r.cdr_encapsulation);
        set(&self.receive_failed, r.receive_failed);
    }

    fn load(&self) -> BusRejects {
        let get = |a: &AtomicU64| a.load(Ordering::Relaxed);
        BusRejects {
            invalid_flag: get(&self.invalid_flag),
            non_zero_padding: get(&self.non_zero_padding),
            cdr_truncated: get(&self.cdr_truncated),
            cdr_malformed: get(&self.cdr_malformed),
            cdr_encapsulation: get(&self.cdr_encapsulation),
            receive_failed: get(&self.receive_failed),
        }
    }
}

/// What the side thread did, when it ends.
#[derive(Debug, Clone, Default)]
pub struct SideStats {
    pub outlets: Vec<OutletStats>,
    pub inbound: Vec<InboundStats>,
}

impl SideStats {
    /// Its losses, for the process's stats file.
    pub fn counts(&self) -> crate::stats::SideCounts {
        crate::stats::SideCounts {
            outlet_refused: self.outlets.iter().map(|o| o.refused).sum(),
            inbound_dropped: self.inbound.iter().map(|i| i.dropped).sum(),
            inbound_errors: self.inbound.iter().map(|i| i.errors).sum(),
        }
    }
}

/// Adds `side`'s losses to the stats file `name` the loop wrote into `dir` (the side stops
/// after the loop): read, set, written again, typed.
pub fn record_side_counts<T>(
    dir: &std::path::Path,
    name: &str,
    side: Option<&SideStats>,
    set: impl FnOnce(&mut T, crate::stats::SideCounts),
) -> Result<(), crate::stats::StatsError>
where
    T: serde::Serialize + serde::de::DeserializeOwned,
{
    let Some(side) = side else { return Ok(()) };
    let mut stats: T = crate::stats::read_stats(dir, name)?;
    set(&mut stats, side.counts());
    crate::stats::write_stats(dir, name, &stats)
}

/// The loop's end of an inbound subscription: a bounded lock-free queue that the side thread
/// fills from DDS. `pop` never blocks and never calls DDS.
pub struct Inbox<M> {
    rx: rtrb::Consumer<M>,
    topic: &'static str,
    rejected: Arc<SharedRejects>,
}

impl<M> Inbox<M> {
    /// The subscription's topic (as given to [`Ros2Side::subscribe`]).
    pub fn topic(&self) -> &'static str {
        self.topic
    }

    /// What the side thread has refused on this subscription so far (malformed samples by
    /// cause, failed receive calls). Lock-free.
    pub fn rejected(&self) -> BusRejects {
        self.rejected.load()
    }

    /// The oldest sample not yet taken, or `None` right now.
    pub fn pop(&mut self) -> Option<M> {
        self.rx.pop().ok()
    }

    /// Samples waiting.
    pub fn len(&self) -> usize {
        self.rx.slots()
    }

    pub fn is_empty(&self) -> bool {
        self.rx.is_empty()
    }
}

/// The side thread's end of an inbound subscription.
trait InboundPump: Send {
    /// Moves what DDS has into the inbox; returns how many samples it took.
    fn pump(&mut self) -> usize;
    /// Remote publishers matched right now.
    fn publishers(&self) -> usize;
    fn report(&self) -> InboundStats;
}

struct Pump<M: RosType> {
    subscriber: Ros2Subscriber<M>,
    tx: rtrb::Producer<M>,
    /// Matched publishers last seen: each change is said on stderr (an operator, or a test,
    /// sees a ground station connect; only from then on does what it sends arrive).
    publishers: usize,
    who: &'static str,
    received: u64,
    dropped: u64,
    errors: u64,
    rejected: BusRejects,
    /// The loop's view of `rejected`.
    shared: Arc<SharedRejects>,
}

impl<M: RosType> InboundPump for Pump<M> {
    fn pump(&mut self) -> usize {
        let publishers = self.subscriber.matched_publishers();
        if publishers != self.publishers {
            self.publishers = publishers;
            say(&format!(
                "{}: {publishers} publisher(s) on {}",
                self.who,
                zulu_bus::ros2::topic_path(self.subscriber.topic())
            ));
        }
        let mut n = 0;
        let before = self.rejected.total();
        loop {
            match self.subscriber.take() {
                Ok(Some(Received::Message(m))) => {
                    n += 1;
                    self.received += 1;
                    if self.tx.push(m).is_err() {
                        self.dropped += 1;
                    }
                }
                // Malformed: never reaches the loop; counted, and the next sample is taken.
                Ok(Some(Received::Rejected(why))) => {
                    n += 1;
                    self.rejected.count(why);
                    if self.rejected.rejected() == 1 {
                        say(&format!(
                            "{}: warning: {}: refused a sample ({}) (counted; said once)",
                            self.who,
                            zulu_bus::ros2::topic_path(self.subscriber.topic()),
                            why.name()
                        ));
                    }
                }
                Ok(None) => break,
                Err(_) => {
                    self.errors += 1;
                    self.rejected.count_receive_failure();
                    break;
                }
            }
        }
        if self.rejected.total() != before {
            self.shared.store(&self.rejected);
        }
        n
    }

    fn publishers(&self) -> usize {
        self.subscriber.matched_publishers()
    }

    fn report(&self) -> InboundStats {
        InboundStats {
            topic: zulu_bus::ros2::topic_path(self.subscriber.topic()),
            received: self.received,
            dropped: self.dropped,
            errors: self.errors,
            rejected: self.rejected,
        }
    }
}

/// Everything the thread will own, gathered before it starts.
struct Parts {
    node: Ros2Node,
    outlets: Outlets,
    rx: rtrb::Consumer<Outbound>,
    inbound: Vec<Box<dyn InboundPump>>,
}

/// The ROS 2 side of one process (see the module docs). Lifecycle:
/// [`Ros2Side::new`] (node and publishers), [`Ros2Side::subscribe`] for each inbound topic,
/// [`Ros2Side::start`] (the thread), [`Ros2Side::tap`] to the loop, [`Ros2Side::stop`].
/// A process with no ROS 2 side (iceoryx2 bus, `[ros2] monitor = false`) gets an inert one:
/// no node, no thread, `tap()` and `subscribe()` give `None`.
pub struct Ros2Side {
    role: Role,
    /// Whether the loop feeds the monitoring publishers (false on an iceoryx2 bus with
    /// `monitor = false`, where the side exists only for the FSW's ground commands).
    monitoring: bool,
    /// `[ros2] monitor_wait_s`: how long [`Self::start`] waits for subscribers.
    wait: Option<Duration>,
    parts: Option<Parts>,
    tap: Option<MonitorTap>,
    thread: Option<JoinHandle<SideStats>>,
}

/// Why a process's ROS 2 side could not be set up or started.
#[derive(Debug, thiserror::Error)]
pub enum Ros2SideError {
    /// Its own node (monitoring or ground commands without a ROS 2 bus) did not open.
    #[error("{0}")]
    Node(#[source] BusError),
    /// A monitoring publisher of process `who` could not be created.
    #[error("{who}: ROS 2 side: {source}")]
    Outlets {
        who: &'static str,
        #[source]
        source: BusError,
    },
    /// An inbound subscription could not be created.
    #[error("{0}")]
    Subscribe(#[source] BusError),
    /// No thread for the side.
    #[error("ROS 2 side thread: {0}")]
    Thread(#[source] std::io::Error),
}

impl Ros2Side {
    /// The ROS 2 side of `role`'s process: on the bus node `bus_node` when the bus is ROS 2
    /// (a handle to the same node: one node per process), else, when `[ros2] monitor` is on
    /// (or, for the FSW, `[ros2] ground_commands`), on a node `/zulu/<role>` of its own; else
    /// inert. Without monitoring (ground commands only) `tap()` gives `None`: nothing is
    /// published. Creates every monitoring publisher (before the flight, so subscribers can
    /// match them first).
    pub fn new(
        cfg: &ProcessTables,
        role: Role,
        bus_node: Option<&Ros2Node>,
    ) -> Result<Self, Ros2SideError> {
        let who = role.node_name();
        let monitoring = bus_node.is_some() || cfg.ros2.monitor;
        let ground = role == Role::Fsw && cfg.ros2.ground_commands;
        let inert = Self {
            role,
            monitoring: false,
            wait: None,
            parts: None,
            tap: None,
            thread: None,
        };
        let mut node = match bus_node {
            Some(n) => n.clone(),
            None if monitoring || ground => {
                Ros2Node::open(ros2_node_config(cfg, role)).map_err(Ros2SideError::Node)?
            }
            None => return Ok(inert),
        };
        let outlets = Outlets::open(&mut node, role, bus_node.is_some())
            .map_err(|source| Ros2SideError::Outlets { who, source })?;
        // In real time the launcher puts frame 0 this much later (`monitor_start_delay_ns`),
        // so the wait costs no frames.
        let wait = (cfg.ros2.monitor_wait_s > 0.0)
            .then(|| Duration::from_secs_f64(cfg.ros2.monitor_wait_s));
        let frame_ns = (cfg.frame_dt_s() * 1e9).round() as u64;
        let (tap, rx) = MonitorTap::new(&cfg.ros2, frame_ns);
        Ok(Self {
            role,
            monitoring,
            wait,
            parts: Some(Parts {
                node,
                outlets,
                rx,
                inbound: Vec::new(),
            }),
            tap: Some(tap),
            thread: None,
        })
    }

    /// Whether this process has a ROS 2 side at all.
    pub fn is_active(&self) -> bool {
        self.parts.is_some() || self.thread.is_some()
    }

    /// The node's handle (before [`Self::start`]), to create other endpoints on it.
    pub fn node(&mut self) -> Option<&mut Ros2Node> {
        self.parts.as_mut().map(|p| &mut p.node)
    }

    /// An inbound subscription on `topic` (names as [`Ros2Node::ros_subscriber`]: relative
    /// under `/zulu`), taking samples from any node, polled by the side thread into an inbox
    /// of `capacity` samples for the loop (a full inbox drops and counts). Call before
    /// [`Self::start`]; `Ok(None)` for an inert side.
    pub fn subscribe<M: RosType>(
        &mut self,
        topic: &'static str,
        capacity: usize,
    ) -> Result<Option<Inbox<M>>, Ros2SideError> {
        let Some(parts) = self.parts.as_mut() else {
            return Ok(None);
        };
        let subscriber = parts
            .node
            .ros_subscriber::<M>(topic)
            .map_err(Ros2SideError::Subscribe)?;
        let (tx, rx) = rtrb::RingBuffer::new(capacity.max(1));
        let shared = Arc::new(SharedRejects::default());
        parts.inbound.push(Box::new(Pump {
            subscriber,
            tx,
            publishers: 0,
            who: self.role.node_name(),
            received: 0,
            dropped: 0,
            errors: 0,
            rejected: BusRejects::default(),
            shared: Arc::clone(&shared),
        }));
        Ok(Some(Inbox {
            rx,
            topic,
            rejected: shared,
        }))
    }

    /// Starts the thread (non-real-time: spawned before the loop raises its own priority,
    /// not pinned). A no-op for an inert side or a second call. Before, if
    /// `[ros2] monitor_wait_s` > 0, waits up to that long for each monitoring publisher to
    /// have a subscriber and each inbound subscription (the ground commands) a publisher: a
    /// recorder started before the run sees it from frame 0, a ground station is heard from
    /// frame 0 (lockstep flights take seconds; in real time the launcher puts frame 0 that
    /// much later). A timeout is a warning: it flies anyway.
    pub fn start(&mut self) -> Result<(), Ros2SideError> {
        let Some(parts) = self.parts.take() else {
            return Ok(());
        };
        if let Some(wait) = self.wait {
            let monitoring = self.monitoring;
            let ready = |p: &Parts| {
                (!monitoring || p.outlets.all_matched())
                    && p.inbound.iter().all(|i| i.publishers() > 0)
            };
            let deadline = Instant::now() + wait;
            while !ready(&parts) && Instant::now() < deadline {
                std::thread::sleep(Duration::from_millis(10));
            }
            if !ready(&parts) {
                say(&format!(
                    "{}: warning: not every ROS 2 monitoring topic had a subscriber (nor every inbound topic a publisher) after {} s; flying anyway",
                    self.role.node_name(),
                    wait.as_secs_f64()
                ));
            }
        }
        let thread = std::thread::Builder::new()
            .name(format!("zulu-ros2-side-{}", self.role.node_name()))
            .spawn(move || run_side(parts))
            .map_err(Ros2SideError::Thread)?;
        self.thread = Some(thread);
        Ok(())
    }

    /// The loop's end of the monitoring queue (`None` when inert or not monitoring).
    pub fn tap(&mut self) -> Option<&mut MonitorTap> {
        self.tap.as_mut().filter(|_| self.monitoring)
    }

    /// Closes the queue, lets the thread publish what is left, joins it and says what it did
    /// on stderr (one line).
    pub fn stop(mut self) -> Option<SideStats> {
        let who = self.role.node_name();
        let tap_dropped = self.tap.take().map_or(0, |t| t.dropped());
        let thread = self.thread.take()?;
        match thread.join() {
            Ok(stats) => {
                let topics: Vec<String> = stats
                    .outlets
                    .iter()
                    .map(|o| format!("{} {}", o.topic, o.published))
                    .collect();
                let refused: u64 = stats.outlets.iter().map(|o| o.refused).sum();
                let mut line = format!(
                    "{who}: ROS 2 side published {} ({refused} refused, {tap_dropped} dropped at the tap)",
                    topics.join(", ")
                );
                for i in &stats.inbound {
                    line += &format!(
                        "; received {} {} ({} dropped, {} errors, {} refused)",
                        i.topic,
                        i.received,
                        i.dropped,
                        i.errors,
                        i.rejected.rejected()
                    );
                }
                say(&line);
                Some(stats)
            }
            Err(_) => {
                say(&format!("{who}: warning: ROS 2 side thread panicked"));
                None
            }
        }
    }
}

/// The side thread: inbound first (commands are latency-sensitive), then a batch of outbound
/// samples; sleeps when idle; ends when the loop closed the queue and it is drained.
fn run_side(mut parts: Parts) -> SideStats {
    loop {
        let mut busy = false;
        for inbound in &mut parts.inbound {
            busy |= inbound.pump() > 0;
        }
        for _ in 0..OUTBOUND_BATCH {
            match parts.rx.pop() {
                Ok(sample) => {
                    parts.outlets.publish(sample);
                    busy = true;
                }
                Err(_) => break,
            }
        }
        if !busy {
            if parts.rx.is_abandoned() && parts.rx.is_empty() {
                break;
            }
            std::thread::sleep(SIDE_IDLE_SLEEP);
        }
    }
    let stats = SideStats {
        outlets: parts.outlets.report(),
        inbound: parts.inbound.iter().map(|i| i.report()).collect(),
    };
    if stats.outlets.iter().any(|o| o.published > 0) {
        std::thread::sleep(SIDE_LINGER);
    }
    drop(parts.node);
    stats
}

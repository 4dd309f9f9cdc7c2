//! A process's ROS 2 node: one DDS participant in the run's domain, one node under `/zulu`,
//! and the thread that keeps matched-endpoint counts and writer identities up to date.

use std::sync::{Arc, Mutex};

use ros2_client::builtin_topics::ros_discovery;
use ros2_client::dds::{Context, ContextOptions, Node};
use ros2_client::qos::{Durability, History, WhenFull};
use ros2_client::{MessageTypeName, Name, NodeName, NodeOptions, QosProfile};

use serde::{de::DeserializeOwned, Serialize};
use zulu_msgs::WireCheck;

use super::decode::Decoded;
use super::endpoint::{lock, Ros2Publisher, Ros2Subscriber};
use super::matching::{self, Matches, NodeRef, ParticipantInfo};
use super::qos::bus_qos;
use super::standard::RosType;
use super::Ros2Config;
use crate::{BusError, BusMessage, BusNode, Topic};

/// The namespace of every Zulu node and topic.
pub const NAMESPACE: &str = "/zulu";

/// One process on the ROS 2 bus: the node `/zulu/<node_name>` in the configured DDS domain.
///
/// Opening it starts a thread (`zulu-ros2-match`, see `matching.rs`) that tracks matched
/// endpoints and which node owns which writer; it ends when the node and all its endpoints are
/// dropped. Endpoints are created with the one bus QoS ([`super::bus_qos`]).
///
/// A clone is another handle to the same node (one DDS participant, one entry in the ROS
/// graph): a process whose bus is ROS 2 gives one to its non-real-time ROS 2 side thread, so
/// `ros2 node list` shows one `/zulu/fsw`, with the bus and the monitoring endpoints under it.
#[derive(Clone)]
pub struct Ros2Node {
    node: Arc<Mutex<Node>>,
    matches: Arc<Matches>,
    config: Ros2Config,
    domain_id: u16,
    qos: QosProfile,
}

impl Ros2Node {
    /// Joins the domain of `config` (see [`Ros2Config::resolve_domain_id`]) as the node
    /// `/zulu/<config.node_name>`.
    pub fn open(config: Ros2Config) -> Result<Self, BusError> {
        let domain_id = config.resolve_domain_id()?;
        let open_err = |reason: String| BusError::Open {
            transport: "ros2",
            node: format!("{NAMESPACE}/{}", config.node_name),
            reason,
        };
        let name = NodeName::new(NAMESPACE, &config.node_name)
            .map_err(|e| open_err(format!("bad node name: {e}")))?;
        let options = security_options(&config, ContextOptions::new().domain_id(domain_id))
            .map_err(|e| open_err(e.to_string()))?;
        let context = Context::with_options(options)
            .map_err(|e| open_err(format!("DDS participant in domain {domain_id}: {e}")))?;
        // A rosout writer like every ROS node, but no parameter services: the bus node only
        // publishes and subscribes its topics (and stays read-only for ground tools).
        let options = NodeOptions::new()
            .enable_rosout(true)
            .start_parameter_services(false);
        let mut node = context
            .new_node(name, options)
            .map_err(|e| open_err(format!("{e:?}")))?;
        // Which node owns which writer: every ROS 2 participant publishes it (transient-local,
        // so those that started earlier are heard too).
        let discovery_qos = QosProfile::publisher_default()
            .reliability_reliable(WhenFull::Fail)
            .durability(Durability::TransientLocal)
            .history(History::KeepLast { depth: 100 });
        let discovery_topic = context
            .create_topic(
                ros_discovery::TOPIC_NAME.to_string(),
                MessageTypeName::new("rmw_dds_common", "ParticipantEntitiesInfo"),
                &discovery_qos,
            )
            .map_err(|e| open_err(format!("ros_discovery_info topic: {e}")))?;
        let discovery = node
            .create_subscription::<ParticipantInfo>(&discovery_topic, None)
            .map_err(|e| open_err(format!("ros_discovery_info reader: {e}")))?;
        let matches = matching::track(&context.domain_participant(), discovery)
            .map_err(|e| open_err(format!("match-tracking thread: {e}")))?;
        let qos = bus_qos(config.publish_max_block);
        Ok(Self {
            node: Arc::new(Mutex::new(node)),
            matches,
            config,
            domain_id,
            qos,
        })
    }

    /// The DDS domain this node joined.
    pub fn domain_id(&self) -> u16 {
        self.domain_id
    }

    /// `/zulu/<node_name>`.
    pub fn fully_qualified_name(&self) -> String {
        lock(&self.node).fully_qualified_name()
    }

    /// The configuration the node was opened with.
    pub fn config(&self) -> &Ros2Config {
        &self.config
    }

    /// A publisher of any [`RosType`] (a standard-type mirror, or a bus message) on
    /// `topic`: relative names go under `/zulu` (`"imu"` is `/zulu/imu`, `"fsw/health"` is
    /// `/zulu/fsw/health`), absolute ones stay (`"/clock"`).
    pub fn ros_publisher<M: RosType>(
        &mut self,
        topic: &'static str,
    ) -> Result<Ros2Publisher<M>, BusError> {
        self.create_publisher(topic, M::ROS_TYPE)
    }

    /// A subscriber of any [`RosType`] on `topic` (names as in [`Self::ros_publisher`]).
    pub fn ros_subscriber<M: RosType>(
        &mut self,
        topic: &'static str,
    ) -> Result<Ros2Subscriber<M>, BusError> {
        self.create_subscriber(topic, M::ROS_TYPE, None)
    }

    /// The DDS topic of `topic` with type `ros_type` and the bus QoS, for a `kind` endpoint.
    fn ros_topic(
        &self,
        node: &mut Node,
        kind: &'static str,
        topic: &'static str,
        ros_type: &str,
    ) -> Result<ros2_client::dds::rustdds::Topic, BusError> {
        let err = endpoint_error(kind, topic);
        node.create_topic(
            &topic_name(topic).map_err(|e| err(e.to_string()))?,
            message_type_name(ros_type).map_err(|e| err(e.to_string()))?,
            &self.qos,
        )
        .map_err(|e| err(e.to_string()))
    }

    fn create_publisher<M: Serialize + 'static>(
        &mut self,
        topic: &'static str,
        ros_type: &str,
    ) -> Result<Ros2Publisher<M>, BusError> {
        let err = endpoint_error("publisher", topic);
        let mut node = lock(&self.node);
        let ros_topic = self.ros_topic(&mut node, "publisher", topic, ros_type)?;
        let publisher = node
            .create_publisher::<M>(&ros_topic, None)
            .map_err(|e| err(e.to_string()))?;
        drop(node);
        Ok(Ros2Publisher::new(
            topic,
            publisher,
            Arc::clone(&self.node),
            Arc::clone(&self.matches),
        ))
    }

    fn create_subscriber<M: DeserializeOwned + WireCheck + 'static>(
        &mut self,
        topic: &'static str,
        ros_type: &str,
        source: Option<NodeRef>,
    ) -> Result<Ros2Subscriber<M>, BusError> {
        let err = endpoint_error("subscriber", topic);
        let mut node = lock(&self.node);
        let ros_topic = self.ros_topic(&mut node, "subscriber", topic, ros_type)?;
        let subscription = node
            .create_subscription::<Decoded<M>>(&ros_topic, None)
            .map_err(|e| err(e.to_string()))?;
        drop(node);
        Ok(Ros2Subscriber::new(
            topic,
            subscription,
            Arc::clone(&self.node),
            Arc::clone(&self.matches),
            source,
        ))
    }
}

/// Why a node's DDS Security could not be set up, or a name given to ros2-client is none.
#[derive(Debug, thiserror::Error)]
pub enum Ros2SetupError {
    /// The enclave lacks one of the files DDS Security reads.
    #[cfg(feature = "dds-security")]
    #[error("DDS Security: no {file} in the enclave {} (make it with msgs/bus/security/make_keystore.sh)", enclave.display())]
    EnclaveFile {
        file: &'static str,
        enclave: std::path::PathBuf,
    },
    /// A keystore is configured but the build cannot honour it.
    #[cfg(not(feature = "dds-security"))]
    #[error("DDS Security keystore {} given, but this build has no DDS Security (cargo feature dds-security of zulu_bus)", keystore.display())]
    NoSecurity { keystore: std::path::PathBuf },
    /// A topic name ROS does not accept.
    #[error("bad ROS topic name '{path}': {source}")]
    TopicName {
        path: String,
        #[source]
        source: ros2_client::names::NameError,
    },
    /// Not `package/msg/Type`.
    #[error("'{0}' is not a ROS message type name (package/msg/Type)")]
    MessageType(String),
}

/// `options` with DDS Security from the config's keystore, if it has one: the node's enclave
/// must hold every file of it (RustDDS reads them when the participant is made, and refuses
/// an identity or permissions it cannot verify).
#[cfg(feature = "dds-security")]
fn security_options(
    config: &Ros2Config,
    options: ContextOptions,
) -> Result<ContextOptions, Ros2SetupError> {
    let Some(keystore) = &config.keystore else {
        return Ok(options);
    };
    let enclave = config.enclave(keystore);
    for file in [
        "identity_ca.cert.pem",
        "cert.pem",
        "key.pem",
        "permissions_ca.cert.pem",
        "governance.p7s",
        "permissions.p7s",
    ] {
        if !enclave.join(file).is_file() {
            return Err(Ros2SetupError::EnclaveFile { file, enclave });
        }
    }
    // The keystore's identity keys are not password-protected (RustDDS 0.15 cannot read an
    // encrypted one): the keystore directory's permissions protect them.
    Ok(options.enable_security(enclave, String::new()))
}

/// Without the `dds-security` feature a keystore cannot be honoured: refused, never ignored.
#[cfg(not(feature = "dds-security"))]
fn security_options(
    config: &Ros2Config,
    options: ContextOptions,
) -> Result<ContextOptions, Ros2SetupError> {
    match &config.keystore {
        None => Ok(options),
        Some(k) => Err(Ros2SetupError::NoSecurity {
            keystore: k.clone(),
        }),
    }
}

/// The node that owns (publishes) a bus topic: a bus subscriber takes samples only from it.
/// `None` for the ground-command topic: its publisher is the ground station, a foreign node
/// by design, so its subscriber takes any node's samples (and the FSW validates each).
///
/// ```
/// # use zulu_bus::{Topic, ros2::topic_source};
/// assert_eq!(topic_source(Topic::SensorFrame), Some("plant"));
/// assert_eq!(topic_source(Topic::FswHealth), Some("fsw"));
/// assert_eq!(topic_source(Topic::GroundCommand), None);
/// ```
pub fn topic_source(topic: Topic) -> Option<&'static str> {
    match topic {
        Topic::SensorFrame | Topic::PlantTruth | Topic::PlantHealth => Some("plant"),
        Topic::ActuatorCommand | Topic::FswTelemetry | Topic::FswHealth => Some("fsw"),
        Topic::GroundCommand => None,
    }
}

impl BusNode for Ros2Node {
    type Pub<M: BusMessage> = Ros2Publisher<M>;
    type Sub<M: BusMessage> = Ros2Subscriber<M>;

    fn publisher<M: BusMessage>(&mut self, topic: Topic) -> Result<Self::Pub<M>, BusError> {
        self.create_publisher(topic.name(), M::ROS_TYPE)
    }

    fn subscriber<M: BusMessage>(&mut self, topic: Topic) -> Result<Self::Sub<M>, BusError> {
        self.create_subscriber(
            topic.name(),
            M::ROS_TYPE,
            topic_source(topic).map(|owner| (NAMESPACE, owner)),
        )
    }
}

/// The ROS name of a Zulu topic: relative names under [`NAMESPACE`].
///
/// ```
/// # use zulu_bus::ros2::topic_path;
/// assert_eq!(topic_path("fsw/health"), "/zulu/fsw/health");
/// assert_eq!(topic_path("/clock"), "/clock");
/// ```
pub fn topic_path(topic: &str) -> String {
    if topic.starts_with('/') {
        topic.to_string()
    } else {
        format!("{NAMESPACE}/{topic}")
    }
}

/// Maps a reason to the endpoint-creation error of a `kind` endpoint on `topic`.
fn endpoint_error(kind: &'static str, topic: &'static str) -> impl Fn(String) -> BusError + Copy {
    move |reason| BusError::Endpoint {
        kind,
        topic,
        reason,
    }
}

fn topic_name(topic: &str) -> Result<Name, Ros2SetupError> {
    let path = topic_path(topic);
    Name::parse(&path).map_err(|source| Ros2SetupError::TopicName { path, source })
}

/// `zulu_msgs/msg/SensorFrame` as ros2-client's (package, type) pair.
fn message_type_name(ros_type: &str) -> Result<MessageTypeName, Ros2SetupError> {
    match ros_type.split_once("/msg/") {
        Some((package, name)) if !package.is_empty() && !name.is_empty() && !name.contains('/') => {
            Ok(MessageTypeName::new(package, name))
        }
        _ => Err(Ros2SetupError::MessageType(ros_type.to_string())),
    }
}

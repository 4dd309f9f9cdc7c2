//! Configuration of a ROS 2 bus node: which DDS domain, which node name, how long `publish`
//! may wait for a full reliable send window.

use std::path::{Path, PathBuf};
use std::time::Duration;

use crate::BusError;

/// The environment variable ROS 2 uses for the DDS domain. `ros2-client` does not read it
/// itself; [`Ros2Config::resolve_domain_id`] does.
pub const ROS_DOMAIN_ID_ENV: &str = "ROS_DOMAIN_ID";

/// Largest domain id the default RTPS port mapping allows on Linux (ROS 2 "About domain ID":
/// 0-101 are always safe, up to 232 on Linux before the ports overflow).
pub const MAX_DOMAIN_ID: u16 = 232;

/// How one process joins the ROS 2 bus.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Ros2Config {
    /// Node base name under the `/zulu` namespace: `fsw` gives the node `/zulu/fsw`.
    pub node_name: String,
    /// DDS domain id. `None`: `ROS_DOMAIN_ID` from the environment, else 0.
    pub domain_id: Option<u16>,
    /// The longest a reliable `publish` may wait when the send window (unacknowledged
    /// samples: RustDDS 0.15 admits 8192) is full, before it gives up with
    /// `BusError::Send`. Zero (the default) never waits. ros2-client's own default is
    /// 100 ms, far too long for a 100 Hz loop.
    pub publish_max_block: Duration,
    /// DDS Security: a keystore made by `msgs/bus/security/make_keystore.sh`; the node loads
    /// its enclave [`Ros2Config::enclave`] and joins only as that authenticated identity,
    /// with its signed permissions (docs/security.md). `None`: plain DDS, nothing
    /// authenticated. Needs the `dds-security` feature: without it, opening a node with a
    /// keystore is an error (never a silent fallback to plain DDS).
    pub keystore: Option<PathBuf>,
}

impl Ros2Config {
    /// A node called `node_name` (`fsw`, `plant`) in the domain from the environment, with
    /// a `publish` that never waits.
    pub fn new(node_name: impl Into<String>) -> Self {
        Self {
            node_name: node_name.into(),
            domain_id: None,
            publish_max_block: Duration::ZERO,
            keystore: None,
        }
    }

    /// The same with DDS Security from `keystore` (see [`Ros2Config::keystore`]).
    pub fn with_keystore(mut self, keystore: impl Into<PathBuf>) -> Self {
        self.keystore = Some(keystore.into());
        self
    }

    /// This node's enclave in `keystore`: `<keystore>/enclaves/zulu/<node_name>` (the SROS2
    /// layout: `identity_ca.cert.pem`, `cert.pem`, `key.pem`, `permissions_ca.cert.pem`,
    /// `governance.p7s`, `permissions.p7s`).
    pub fn enclave(&self, keystore: &Path) -> PathBuf {
        keystore
            .join("enclaves")
            .join(super::NAMESPACE.trim_start_matches('/'))
            .join(&self.node_name)
    }

    /// The same in domain `domain_id` (tests give each test its own).
    pub fn with_domain_id(mut self, domain_id: u16) -> Self {
        self.domain_id = Some(domain_id);
        self
    }

    /// The DDS domain this config joins: the configured id, else `ROS_DOMAIN_ID`, else 0.
    /// An id out of 0..=232, or a `ROS_DOMAIN_ID` that is not such a number, is an error
    /// that names where the value came from.
    ///
    /// ```
    /// use zulu_bus::ros2::Ros2Config;
    /// assert_eq!(Ros2Config::new("fsw").with_domain_id(42).resolve_domain_id().unwrap(), 42);
    /// assert!(Ros2Config::new("fsw").with_domain_id(300).resolve_domain_id().is_err());
    /// ```
    pub fn resolve_domain_id(&self) -> Result<u16, BusError> {
        let env = std::env::var(ROS_DOMAIN_ID_ENV).ok();
        domain_id_from(self.domain_id, env.as_deref()).map_err(|e| BusError::Open {
            transport: "ros2",
            node: self.node_name.clone(),
            reason: e.to_string(),
        })
    }
}

/// Why no DDS domain could be chosen.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum DomainIdError {
    /// The configured `domain_id` is above [`MAX_DOMAIN_ID`].
    #[error("domain id {0} out of range 0..={MAX_DOMAIN_ID}")]
    OutOfRange(u16),
    /// [`ROS_DOMAIN_ID_ENV`] holds something else than an integer 0..=[`MAX_DOMAIN_ID`]
    /// (the text as found, trimmed).
    #[error("{ROS_DOMAIN_ID_ENV}='{0}' is not a domain id (an integer 0..={MAX_DOMAIN_ID})")]
    BadEnvironment(String),
}

/// The domain from a configured value or the environment's text (pure, for tests).
pub(crate) fn domain_id_from(
    configured: Option<u16>,
    env: Option<&str>,
) -> Result<u16, DomainIdError> {
    if let Some(id) = configured {
        return if id <= MAX_DOMAIN_ID {
            Ok(id)
        } else {
            Err(DomainIdError::OutOfRange(id))
        };
    }
    match env.map(str::trim) {
        None | Some("") => Ok(0),
        Some(text) => match text.parse::<u16>() {
            Ok(id) if id <= MAX_DOMAIN_ID => Ok(id),
            _ => Err(DomainIdError::BadEnvironment(text.to_string())),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn configured_id_wins_over_the_environment() {
        assert_eq!(domain_id_from(Some(7), Some("9")), Ok(7));
    }

    #[test]
    fn environment_then_zero() {
        assert_eq!(domain_id_from(None, Some("9")), Ok(9));
        assert_eq!(domain_id_from(None, Some(" 12 ")), Ok(12));
        assert_eq!(domain_id_from(None, Some("")), Ok(0));
        assert_eq!(domain_id_from(None, None), Ok(0));
    }

    #[test]
    fn bad_ids_are_refused_with_their_source() {
        let e = domain_id_from(None, Some("abc")).unwrap_err().to_string();
        assert!(
            e.contains("ROS_DOMAIN_ID='abc'") && e.contains("0..=232"),
            "{e}"
        );
        assert!(domain_id_from(None, Some("233")).is_err());
        assert!(domain_id_from(None, Some("-1")).is_err());
        assert_eq!(
            domain_id_from(Some(233), None),
            Err(DomainIdError::OutOfRange(233))
        );
        assert!(domain_id_from(Some(233), None)
            .unwrap_err()
            .to_string()
            .contains("233"));
    }
}

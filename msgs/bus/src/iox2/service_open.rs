//! Opening a service that the peer process may be creating at the same moment, without
//! iceoryx2's 25 ms waits.
//!
//! `open_or_create` of iceoryx2 0.10 sleeps a fixed `IO_TICK_TIME` (25 ms) whenever it finds
//! the service half made by another process (the static description written, the dynamic
//! segment not yet there), and the plant and the FSW open the same five services at the same
//! moment, in opposite orders: measured here, 25-550 ms of a flight's start-up went to those
//! sleeps. This looks first ([`ipc::Service::details`] does not wait): a finished service is
//! opened, a missing one is created, and one that another process is creating or removing
//! right now is looked at again [`POLL`] later. iceoryx2's own `open_or_create` remains the
//! fallback after [`FALLBACK_AFTER`], so a service stuck half made (its creator died) ends as
//! it always did: iceoryx2's error after its own creation timeout.

use std::time::{Duration, Instant};

use iceoryx2::config::Config;
use iceoryx2::prelude::*;
use iceoryx2::service::builder::publish_subscribe::{
    PublishSubscribeCreateError, PublishSubscribeOpenError, PublishSubscribeOpenOrCreateError,
};

/// How long to wait before looking again at a service another process is creating (its
/// creation takes 0.1-0.3 ms on tmpfs).
pub(super) const POLL: Duration = Duration::from_micros(100);

/// After this long, iceoryx2's own `open_or_create` decides (with its own timeout).
pub(super) const FALLBACK_AFTER: Duration = Duration::from_millis(500);

/// What was found when looking at a service.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Found {
    /// Complete: static description and dynamic segment.
    Ready,
    /// No trace of it.
    Missing,
    /// Half made or half removed by another process.
    InFlux,
}

fn look(name: &ServiceName, config: &Config) -> Found {
    match ipc::Service::details(name, config, MessagingPattern::PublishSubscribe) {
        Ok(Some(d)) if d.dynamic_details.is_some() => Found::Ready,
        Ok(None) => Found::Missing,
        Ok(Some(_)) | Err(_) => Found::InFlux,
    }
}

/// Opens the service `name` if it is complete, creates it if it does not exist, and waits
/// [`POLL`] while another process is making or removing it; after [`FALLBACK_AFTER`],
/// `fallback` (iceoryx2's `open_or_create`). Errors other than "someone else got there
/// first" end it at once.
pub(super) fn open_or_create<F>(
    name: &ServiceName,
    config: &Config,
    mut open: impl FnMut() -> Result<F, PublishSubscribeOpenError>,
    mut create: impl FnMut() -> Result<F, PublishSubscribeCreateError>,
    fallback: impl FnOnce() -> Result<F, PublishSubscribeOpenOrCreateError>,
) -> Result<F, PublishSubscribeOpenOrCreateError> {
    let start = Instant::now();
    while start.elapsed() < FALLBACK_AFTER {
        match look(name, config) {
            Found::Ready => match open() {
                Ok(f) => return Ok(f),
                // Removed (its last user left) or replaced between the look and the open.
                Err(
                    PublishSubscribeOpenError::DoesNotExist
                    | PublishSubscribeOpenError::HangsInCreation
                    | PublishSubscribeOpenError::IsMarkedForDestruction,
                ) => {}
                Err(e) => return Err(e.into()),
            },
            Found::Missing => match create() {
                Ok(f) => return Ok(f),
                // The peer created it first: open it next round.
                Err(
                    PublishSubscribeCreateError::AlreadyExists
                    | PublishSubscribeCreateError::IsBeingCreatedByAnotherInstance
                    | PublishSubscribeCreateError::HangsInCreation,
                ) => {}
                Err(e) => return Err(e.into()),
            },
            Found::InFlux => {}
        }
        std::thread::sleep(POLL);
    }
    fallback()
}

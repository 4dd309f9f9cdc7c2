//! iceoryx2 publisher and subscriber of one topic.

use iceoryx2::port::publisher::Publisher as IoxPublisher;
use iceoryx2::port::subscriber::Subscriber as IoxSubscriber;
use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::publish_subscribe::PortFactory as PubSubPortFactory;

/// The iceoryx2 publish-subscribe service of one message type.
pub(super) type PubSubFactory<M> = PubSubPortFactory<ipc::Service, M, ()>;

use crate::{accept, BusError, BusMessage, Publisher, Received, Subscriber, Topic};

/// Sends `M` on one topic; the message is copied once into shared memory.
pub struct Iox2Publisher<M: BusMessage> {
    service: PubSubFactory<M>,
    port: IoxPublisher<ipc::Service, M, ()>,
    topic: Topic,
}

impl<M: BusMessage> Iox2Publisher<M> {
    pub(super) fn new(service: PubSubFactory<M>, topic: Topic) -> Result<Self, BusError> {
        let port = service
            .publisher_builder()
            // Overflow drops the oldest sample in the subscriber's buffer; never block.
            .backpressure_strategy(BackpressureStrategy::DiscardData)
            .create()
            .map_err(|e| BusError::Endpoint {
                kind: "publisher",
                topic: topic.name(),
                reason: format!("{e:?}"),
            })?;
        Ok(Self {
            service,
            port,
            topic,
        })
    }
}

impl<M: BusMessage> Publisher<M> for Iox2Publisher<M> {
    fn publish(&mut self, msg: &M) -> Result<(), BusError> {
        self.port
            .send_copy(*msg)
            .map(|_delivered| ())
            .map_err(|e| BusError::Send {
                topic: self.topic.name(),
                reason: format!("{e:?}"),
            })
    }

    fn subscriber_count(&self) -> usize {
        self.service.dynamic_config().number_of_subscribers()
    }
}

/// Receives `M` on one topic, oldest first.
///
/// A sample is another process's bytes in shared memory. `M` is valid for every bit pattern
/// (`FromBytes`), so copying it out is defined whatever those bytes are; the copy then goes
/// through the message's [`zulu_msgs::WireCheck`] ([`accept`]), and a flag byte other than
/// 0/1 or a non-zero padding byte is handed over as a rejection, not as a message.
pub struct Iox2Subscriber<M: BusMessage> {
    service: PubSubFactory<M>,
    port: IoxSubscriber<ipc::Service, M, ()>,
    topic: Topic,
}

impl<M: BusMessage> Iox2Subscriber<M> {
    pub(super) fn new(service: PubSubFactory<M>, topic: Topic) -> Result<Self, BusError> {
        let port = service
            .subscriber_builder()
            .buffer_size(super::SUBSCRIBER_BUFFER)
            .create()
            .map_err(|e| BusError::Endpoint {
                kind: "subscriber",
                topic: topic.name(),
                reason: format!("{e:?}"),
            })?;
        Ok(Self {
            service,
            port,
            topic,
        })
    }
}

impl<M: BusMessage> Subscriber<M> for Iox2Subscriber<M> {
    fn try_recv(&mut self) -> Result<Option<Received<M>>, BusError> {
        match self.port.receive() {
            // One copy out of shared memory (the publisher cannot change it under the check),
            // released with the sample at the end of this arm.
            Ok(Some(sample)) => Ok(Some(accept(*sample.payload()))),
            Ok(None) => Ok(None),
            Err(e) => Err(BusError::Receive {
                topic: self.topic.name(),
                reason: format!("{e:?}"),
            }),
        }
    }

    fn publisher_count(&self) -> usize {
        self.service.dynamic_config().number_of_publishers()
    }
}

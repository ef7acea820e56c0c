//! A live sensor: the RDT client's samples through the push segmenter, each push handed out
//! with the packet counts of its time in the stream.

use fo_sense::WrenchSample;

use crate::NetFtError;
use crate::client::NetFtClient;
use crate::sequence::PacketCounts;
use fo_sense::segment::{Push, SegmentConfig, Segmenter};

/// One push of a live stream.
#[derive(Debug, Clone, PartialEq)]
pub struct LivePush {
    /// The push and its observation.
    pub push: Push,
    /// What became of the packets from the sample that began the push to its end.
    pub packets: PacketCounts,
}

/// What one [`LiveSensor::poll`] got.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Polled {
    /// The new sample, if one came.
    pub sample: Option<WrenchSample>,
    /// The push it completed, if any.
    pub push: Option<LivePush>,
}

/// A streaming client and a segmenter: samples in from the device, pushes out.
#[derive(Debug)]
pub struct LiveSensor {
    client: NetFtClient,
    segmenter: Segmenter,
    at_push_start: PacketCounts,
}

impl LiveSensor {
    /// A live sensor reading `client` (started or not) and splitting its stream by `config`.
    pub fn new(client: NetFtClient, config: &SegmentConfig) -> Result<Self, NetFtError> {
        Ok(Self {
            client,
            segmenter: Segmenter::new(config)?,
            at_push_start: PacketCounts::default(),
        })
    }

    /// Waits for the next sample (at most the client's `poll_s`) and gives it to the
    /// segmenter; errors are the client's ([`NetFtClient::next_sample`]).
    pub fn poll(&mut self) -> Result<Polled, NetFtError> {
        let Some(sample) = self.client.next_sample()? else {
            return Ok(Polled::default());
        };
        let was_in_push = self.segmenter.in_push();
        let push = self
            .segmenter
            .push(&sample)
            .map(|push| self.with_packets(push));
        if !was_in_push && self.segmenter.in_push() {
            self.at_push_start = *self.client.counts();
        }
        Ok(Polled {
            sample: Some(sample),
            push,
        })
    }

    /// Ends the stream's segmentation: the push in progress, if any (marked incomplete).
    pub fn finish(&mut self) -> Option<LivePush> {
        self.segmenter.finish().map(|push| self.with_packets(push))
    }

    fn with_packets(&self, push: Push) -> LivePush {
        LivePush {
            push,
            packets: self.client.counts().since(&self.at_push_start),
        }
    }

    /// The client (its counts, its address).
    #[must_use]
    pub fn client(&self) -> &NetFtClient {
        &self.client
    }

    /// The client, to start, stop or tare the device.
    pub fn client_mut(&mut self) -> &mut NetFtClient {
        &mut self.client
    }

    /// The segmenter (pushes so far, contacts it did not count as pushes).
    #[must_use]
    pub fn segmenter(&self) -> &Segmenter {
        &self.segmenter
    }
}

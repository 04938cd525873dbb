//! The encoders of navdata, the drone's side (the emulator speaks it): a
//! datagram's bytes with its checksum, and the options of the typed views
//! the emulator sends.

use super::parse::checksum;
use super::views::Demo;
use super::{tag, NavOption, Navdata, CHECKSUM_TAG, MAGIC};

impl Navdata {
    /// The datagram's bytes, with its checksum.
    pub fn encode(&self) -> Vec<u8> {
        let mut b =
            Vec::with_capacity(24 + self.options.iter().map(|o| 4 + o.data.len()).sum::<usize>());
        for w in [MAGIC, self.state.0, self.sequence, self.vision_flag] {
            b.extend_from_slice(&w.to_le_bytes());
        }
        for o in &self.options {
            b.extend_from_slice(&o.tag.to_le_bytes());
            b.extend_from_slice(&((o.data.len() + 4) as u16).to_le_bytes());
            b.extend_from_slice(&o.data);
        }
        let sum = checksum(&b);
        b.extend_from_slice(&CHECKSUM_TAG.to_le_bytes());
        b.extend_from_slice(&8u16.to_le_bytes());
        b.extend_from_slice(&sum.to_le_bytes());
        b
    }
}

/// A writer for the encoders of the typed options.
#[derive(Default)]
struct Out(Vec<u8>);

impl Out {
    fn put(&mut self, b: &[u8]) -> &mut Out {
        self.0.extend_from_slice(b);
        self
    }
    fn u32(&mut self, v: u32) -> &mut Out {
        self.put(&v.to_le_bytes())
    }
    fn i32(&mut self, v: i32) -> &mut Out {
        self.put(&v.to_le_bytes())
    }
    fn f32s(&mut self, v: &[f32]) -> &mut Out {
        for x in v {
            self.put(&x.to_le_bytes());
        }
        self
    }
}

impl Demo {
    /// The option carrying it.
    pub fn to_option(&self) -> NavOption {
        let mut o = Out::default();
        o.u32(self.ctrl_state).u32(self.battery);
        o.f32s(&[self.theta, self.phi, self.psi]).i32(self.altitude);
        o.f32s(&self.velocity).u32(self.frame_index);
        o.f32s(&self.detection_rotation)
            .f32s(&self.detection_translation);
        o.u32(self.detection_tag_index)
            .u32(self.detection_camera_type);
        o.f32s(&self.drone_rotation).f32s(&self.drone_translation);
        NavOption {
            tag: tag::DEMO,
            data: o.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::drone::navdata::DroneState;

    #[test]
    fn the_demo_option_holds_its_fields_in_order_and_the_sum_closes_the_datagram() {
        let demo = Demo {
            ctrl_state: 3 << 16 | 1,
            battery: 55,
            altitude: -2,
            drone_translation: [0.0, 0.0, 1.5],
            ..Demo::default()
        };
        let o = demo.to_option();
        assert_eq!((o.tag, o.data.len()), (tag::DEMO, Demo::SIZE));
        assert_eq!(o.data[..8], [1, 0, 3, 0, 55, 0, 0, 0]);
        assert_eq!(o.data[20..24], (-2i32).to_le_bytes());
        assert_eq!(o.data[140..], 1.5f32.to_le_bytes());
        assert_eq!(Demo::decode(&o.data).unwrap(), demo);
        let b = Navdata {
            state: DroneState(5),
            sequence: 9,
            vision_flag: 0,
            options: vec![o],
        }
        .encode();
        assert_eq!(b.len(), 16 + 4 + Demo::SIZE + 8);
        assert_eq!(b[..4], MAGIC.to_le_bytes());
        let at = b.len() - 8;
        assert_eq!(b[at..at + 4], [0xff, 0xff, 8, 0]);
        assert_eq!(b[at + 4..], checksum(&b[..at]).to_le_bytes());
    }
}

//! Decoding the ROS 2 messages of a bag from CDR.
//!
//! A ROS 2 message in a bag is the rmw serialization: a 4-byte encapsulation header
//! (`00 01 00 00` for little-endian CDR, `00 00 00 00` for big-endian; OMG DDS-RTPS
//! 2.3, §10.5, "CDR_LE"/"CDR_BE"), then the fields in order, OMG CDR (CORBA 3.4 Part 2,
//! §9.3): every primitive aligned to its own size counted from the first byte after the
//! header, a string as a `uint32` length that counts its terminating NUL, then its
//! bytes and the NUL. A `std_msgs/msg/Header` is `int32 sec, uint32 nanosec, string
//! frame_id`; the vectors after it are `float64` triples (a pose's position and a
//! quaternion of four, a wrench's force and torque, a twist's linear and angular
//! velocity), aligned to 8.

use serde::Deserialize;

/// The message types forcegen reads, by their ROS 2 names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MessageKind {
    /// `geometry_msgs/msg/WrenchStamped`: its force is read.
    WrenchStamped,
    /// `geometry_msgs/msg/PoseStamped`: its position is read.
    PoseStamped,
    /// `geometry_msgs/msg/TwistStamped`: its linear velocity is read.
    TwistStamped,
}

impl MessageKind {
    /// The ROS 2 type name (`geometry_msgs/msg/WrenchStamped`, …).
    pub fn type_name(self) -> &'static str {
        match self {
            Self::WrenchStamped => "geometry_msgs/msg/WrenchStamped",
            Self::PoseStamped => "geometry_msgs/msg/PoseStamped",
            Self::TwistStamped => "geometry_msgs/msg/TwistStamped",
        }
    }
}

#[derive(Deserialize)]
struct Time {
    sec: i32,
    nanosec: u32,
}
#[derive(Deserialize)]
struct Header {
    stamp: Time,
    frame_id: String,
}
#[derive(Deserialize)]
struct Vector3 {
    x: f64,
    y: f64,
    z: f64,
}
#[derive(Deserialize)]
struct Quaternion {
    _x: f64,
    _y: f64,
    _z: f64,
    _w: f64,
}
#[derive(Deserialize)]
struct Pair {
    first: Vector3,
    _second: Vector3,
}
#[derive(Deserialize)]
struct Pose {
    position: Vector3,
    _orientation: Quaternion,
}
#[derive(Deserialize)]
struct StampedPair {
    header: Header,
    body: Pair,
}
#[derive(Deserialize)]
struct PoseStamped {
    header: Header,
    pose: Pose,
}

/// One decoded message: its header stamp, frame and the vector forcegen reads.
#[derive(Debug, Clone, PartialEq)]
pub struct StampedVector {
    /// Header stamp, nanoseconds since the epoch of the recording's clock.
    pub stamp_ns: i64,
    /// The header's frame.
    pub frame_id: String,
    /// Force (wrench), position (pose) or linear velocity (twist): x, y, z.
    pub value: [f64; 3],
}

/// Decodes one CDR-serialized message of `kind` (the layout in this module's
/// documentation). Errors say what is wrong with the bytes.
pub fn decode_stamped(
    kind: MessageKind,
    data: &[u8],
) -> std::result::Result<StampedVector, String> {
    if data.len() < 4 {
        return Err(format!("{} bytes, shorter than the 4-byte CDR header", data.len()));
    }
    let payload = &data[4..];
    let little = match (data[0], data[1]) {
        (0, 1) => true,
        (0, 0) => false,
        (a, b) => {
            return Err(format!(
                "encapsulation {a:02x} {b:02x} is not plain CDR (00 00 or 00 01): another \
                 serialization than ROS 2's default"
            ));
        }
    };
    fn de<'a, T: Deserialize<'a>>(p: &'a [u8], little: bool) -> std::result::Result<T, String> {
        let r = if little {
            cdr_encoding::from_bytes::<T, byteorder::LittleEndian>(p)
        } else {
            cdr_encoding::from_bytes::<T, byteorder::BigEndian>(p)
        };
        r.map(|(v, _)| v).map_err(|e| format!("CDR: {e}"))
    }
    let (header, v) = match kind {
        MessageKind::WrenchStamped | MessageKind::TwistStamped => {
            let m: StampedPair = de(payload, little)?;
            (m.header, m.body.first)
        }
        MessageKind::PoseStamped => {
            let m: PoseStamped = de(payload, little)?;
            (m.header, m.pose.position)
        }
    };
    if header.stamp.nanosec >= 1_000_000_000 {
        return Err(format!("header stamp nanosec = {} is not below 10⁹", header.stamp.nanosec));
    }
    Ok(StampedVector {
        stamp_ns: i64::from(header.stamp.sec) * 1_000_000_000 + i64::from(header.stamp.nanosec),
        frame_id: header.frame_id,
        value: [v.x, v.y, v.z],
    })
}

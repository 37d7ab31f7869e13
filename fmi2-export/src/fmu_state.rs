//! FMU states: snapshots of an instance, and their serialized form.
//!
//! Layout of a serialized state (all integers little-endian):
//! magic `FMI2SNAP` (8 bytes) | format version u16 | FNV-1a hash of the GUID u64 |
//! payload length u32 | CRC-32 of the payload u32 | payload (postcard encoding of the
//! snapshot). Every field is checked before the payload is decoded, so a truncated,
//! corrupted or foreign buffer is refused with a reason and never read out of bounds.

use crate::instance::Core;
use crate::Model;

const MAGIC: &[u8; 8] = b"FMI2SNAP";
/// Raised whenever the snapshot's payload changes shape (a model's state gains or loses a
/// field), so that a state saved by an earlier build is refused with a reason rather than
/// decoded into the wrong fields. 2: the plant's integrator keeps its last step's increment.
const FORMAT_VERSION: u16 = 2;
const HEADER_LEN: usize = 8 + 2 + 8 + 4 + 4;

#[derive(Clone)]
pub struct Snapshot<M: Model> {
    pub(crate) core: Core<M>,
}

impl<M: Model> Snapshot<M> {
    pub(crate) fn of(core: &Core<M>) -> Self {
        Snapshot { core: core.clone() }
    }
}

/// FNV-1a of the GUID; a `const fn` so that the per-call instance check is a constant.
pub const fn guid_hash(guid: &str) -> u64 {
    let bytes = guid.as_bytes();
    let mut h = 0xcbf2_9ce4_8422_2325_u64;
    let mut i = 0;
    while i < bytes.len() {
        h = (h ^ bytes[i] as u64).wrapping_mul(0x0100_0000_01b3);
        i += 1;
    }
    h
}

pub fn serialize<M: Model>(snapshot: &Snapshot<M>) -> Result<Vec<u8>, String> {
    let payload = postcard::to_allocvec(&snapshot.core)
        .map_err(|e| format!("FMU state could not be encoded: {e}"))?;
    let length =
        u32::try_from(payload.len()).map_err(|_| "FMU state larger than 4 GiB".to_string())?;
    let mut out = Vec::with_capacity(HEADER_LEN + payload.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&guid_hash(M::GUID).to_le_bytes());
    out.extend_from_slice(&length.to_le_bytes());
    out.extend_from_slice(&crc32fast::hash(&payload).to_le_bytes());
    out.extend_from_slice(&payload);
    Ok(out)
}

fn field<const N: usize>(bytes: &[u8], at: usize) -> Result<[u8; N], String> {
    bytes
        .get(at..at + N)
        .and_then(|s| s.try_into().ok())
        .ok_or_else(|| {
            format!(
                "truncated: {} bytes, the header alone needs {HEADER_LEN}",
                bytes.len()
            )
        })
}

pub fn deserialize<M: Model>(bytes: &[u8]) -> Result<Snapshot<M>, String> {
    let magic: [u8; 8] = field(bytes, 0)?;
    if &magic != MAGIC {
        return Err("not a serialized FMU state of this FMU (wrong magic bytes)".into());
    }
    let version = u16::from_le_bytes(field(bytes, 8)?);
    if version != FORMAT_VERSION {
        return Err(format!(
            "serialized with format version {version}, this FMU reads version {FORMAT_VERSION}"
        ));
    }
    let guid = u64::from_le_bytes(field(bytes, 10)?);
    if guid != guid_hash(M::GUID) {
        return Err(format!(
            "the state belongs to another FMU (GUID differs from {})",
            M::GUID
        ));
    }
    let length = u32::from_le_bytes(field(bytes, 18)?) as usize;
    let crc = u32::from_le_bytes(field(bytes, 22)?);
    let payload = &bytes[HEADER_LEN..];
    if payload.len() != length {
        return Err(format!(
            "payload is {} bytes, the header says {length}",
            payload.len()
        ));
    }
    if crc32fast::hash(payload) != crc {
        return Err("checksum mismatch: the state was corrupted".into());
    }
    let core: Core<M> =
        postcard::from_bytes(payload).map_err(|e| format!("payload does not decode: {e}"))?;
    if !core.time.is_finite() {
        return Err("the state's time is not finite".into());
    }
    Ok(Snapshot { core })
}

//! The byte format of `fmi2SerializeFMUstate`: a postcard payload inside an envelope that lets
//! `fmi2DeSerializeFMUstate` reject bytes that are truncated, corrupted or from another model.
//!
//! Layout (integers little-endian): magic `GHVFMUS2` · GUID length (u32) · GUID · variable-table
//! checksum (u32) · payload length (u64) · CRC-32 of everything before it and of the payload
//! (u32) · payload.

use serde::{de::DeserializeOwned, Serialize};

use crate::model::{ModelInfo, Variable};

const MAGIC: &[u8; 8] = b"GHVFMUS2";

/// Which model and which build of its variable table a state belongs to: a state from a build
/// whose table differs (even under the same GUID) would put values under other meanings.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Identity<'a> {
    pub guid: &'a str,
    pub table: u32,
}

impl Identity<'static> {
    pub fn of(info: &'static ModelInfo) -> Identity<'static> {
        Identity {
            guid: info.guid,
            table: table_checksum(info.variables),
        }
    }
}

/// CRC-32 of the table's every attribute (its `Debug` text, which prints floats exactly).
pub fn table_checksum(table: &[Variable]) -> u32 {
    crc32fast::hash(format!("{table:?}").as_bytes())
}

#[derive(Debug, thiserror::Error)]
pub enum EnvelopeError {
    #[error("serialized FMU state is truncated ({0} bytes)")]
    Truncated(usize),
    #[error("serialized FMU state does not start with the expected magic bytes")]
    BadMagic,
    #[error("serialized FMU state belongs to model GUID {found}, not {expected}")]
    WrongModel { found: String, expected: String },
    #[error(
        "serialized FMU state was made by a build with another variable table (checksum \
         {found:08x}, this build {expected:08x})"
    )]
    OtherTable { found: u32, expected: u32 },
    #[error("serialized FMU state declares {declared} payload bytes but has {actual}")]
    Length { declared: u64, actual: usize },
    #[error("serialized FMU state fails its checksum (corrupted bytes)")]
    Checksum,
    #[error("serialized FMU state payload: {0}")]
    Payload(#[from] postcard::Error),
}

/// The envelope around `value` for the model and table `id`.
pub fn seal<T: Serialize>(id: Identity, value: &T) -> Result<Vec<u8>, EnvelopeError> {
    let payload = postcard::to_allocvec(value)?;
    // A GUID is a few dozen bytes, far below u32::MAX.
    let guid_len = id.guid.len() as u32;
    let mut bytes = Vec::with_capacity(MAGIC.len() + 20 + id.guid.len() + payload.len());
    bytes.extend_from_slice(MAGIC);
    bytes.extend_from_slice(&guid_len.to_le_bytes());
    bytes.extend_from_slice(id.guid.as_bytes());
    bytes.extend_from_slice(&id.table.to_le_bytes());
    bytes.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    let crc = checksum(&bytes, &payload);
    bytes.extend_from_slice(&crc.to_le_bytes());
    bytes.extend_from_slice(&payload);
    Ok(bytes)
}

/// The value inside `bytes`, checked to be whole, uncorrupted and of the model and table `id`.
pub fn open<T: DeserializeOwned>(id: Identity, bytes: &[u8]) -> Result<T, EnvelopeError> {
    let mut rest = bytes;
    let mut take = |n: usize| -> Result<&[u8], EnvelopeError> {
        if rest.len() < n {
            return Err(EnvelopeError::Truncated(bytes.len()));
        }
        let (head, tail) = rest.split_at(n);
        rest = tail;
        Ok(head)
    };
    if take(MAGIC.len())? != MAGIC {
        return Err(EnvelopeError::BadMagic);
    }
    let guid_len = u32::from_le_bytes(fixed(take(4)?)) as usize;
    let found = take(guid_len)?;
    if found != id.guid.as_bytes() {
        return Err(EnvelopeError::WrongModel {
            found: String::from_utf8_lossy(found).into_owned(),
            expected: id.guid.to_owned(),
        });
    }
    let table = u32::from_le_bytes(fixed(take(4)?));
    if table != id.table {
        return Err(EnvelopeError::OtherTable {
            found: table,
            expected: id.table,
        });
    }
    let declared = u64::from_le_bytes(fixed(take(8)?));
    let crc = u32::from_le_bytes(fixed(take(4)?));
    let header_len = bytes.len() - rest.len() - 4;
    let payload = rest;
    if declared != payload.len() as u64 {
        return Err(EnvelopeError::Length {
            declared,
            actual: payload.len(),
        });
    }
    if checksum(&bytes[..header_len], payload) != crc {
        return Err(EnvelopeError::Checksum);
    }
    Ok(postcard::from_bytes(payload)?)
}

fn checksum(header: &[u8], payload: &[u8]) -> u32 {
    let mut h = crc32fast::Hasher::new();
    h.update(header);
    h.update(payload);
    h.finalize()
}

fn fixed<const N: usize>(s: &[u8]) -> [u8; N] {
    let mut a = [0; N];
    a.copy_from_slice(s);
    a
}

#[cfg(test)]
mod tests {
    use super::*;

    const GUID: Identity = Identity {
        guid: "{test-guid}",
        table: 0x1234_5678,
    };

    fn sample() -> Vec<u8> {
        seal(GUID, &(1.5_f64, vec![1_i32, 2, 3], true)).unwrap()
    }

    #[test]
    fn round_trip() {
        let v: (f64, Vec<i32>, bool) = open(GUID, &sample()).unwrap();
        assert_eq!(v, (1.5, vec![1, 2, 3], true));
    }

    #[test]
    fn every_truncation_is_rejected() {
        let bytes = sample();
        for n in 0..bytes.len() {
            assert!(
                open::<(f64, Vec<i32>, bool)>(GUID, &bytes[..n]).is_err(),
                "{n}"
            );
        }
    }

    #[test]
    fn every_flipped_byte_is_rejected() {
        let bytes = sample();
        for i in 0..bytes.len() {
            let mut b = bytes.clone();
            b[i] ^= 0x40;
            assert!(open::<(f64, Vec<i32>, bool)>(GUID, &b).is_err(), "{i}");
        }
    }

    #[test]
    fn other_model_is_rejected() {
        let other = Identity {
            guid: "{other}",
            ..GUID
        };
        let r = open::<(f64, Vec<i32>, bool)>(other, &sample());
        assert!(matches!(r, Err(EnvelopeError::WrongModel { .. })));
    }

    #[test]
    fn other_table_of_the_same_model_is_rejected() {
        let other = Identity {
            table: GUID.table ^ 1,
            ..GUID
        };
        let r = open::<(f64, Vec<i32>, bool)>(other, &sample());
        assert!(matches!(r, Err(EnvelopeError::OtherTable { .. })), "{r:?}");
    }
}

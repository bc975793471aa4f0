//! The byte format of `fmi2SerializeFMUstate`: a postcard payload inside an envelope that lets
//! `fmi2DeSerializeFMUstate` reject bytes that are truncated, corrupted or from another model.
//!
//! Layout (integers little-endian): magic `GHVFMUS8` · GUID length (u32) · GUID · payload length
//! (u64) · CRC-32 of everything before it and of the payload (u32) · payload.
//!
//! The GUID changes with the FMU's contract, not with the fields of a model's state, which
//! postcard writes without names: the magic's digit is raised whenever a serialized struct of
//! either FMU changes, so that bytes of an older layout are refused rather than misread
//! (2: the plant's record of the ranges it is outside gained the altitude; 3: the plant no
//! longer records which inputs were set; 4: the controller records when it last reported a
//! rejected redesign and whether the current run of rejections is unreported; 5: the
//! controller no longer keeps the steady-state map G beside the gains made from it; 6: the
//! controller records every measured variable outside the flight envelope, not the first; 7: the
//! controller's settings hold the requested poles and the command filter's bandwidth; 8: the
//! slave records whether a discarded step ended the simulation). Each
//! FMU's unit test `serialized_state_has_the_layout_its_magic_names` records its state's
//! length for the digit, so that a change of length fails it until the digit is raised; a
//! change that keeps the length (6: `Option<usize>` None and a `u8` 0 are one byte each) the
//! test cannot see, and the digit is raised by hand.

use serde::{de::DeserializeOwned, Serialize};

const MAGIC: &[u8; 8] = b"GHVFMUS8";

#[derive(Debug, thiserror::Error)]
pub enum EnvelopeError {
    #[error("serialized FMU state is truncated ({0} bytes)")]
    Truncated(usize),
    #[error("serialized FMU state does not start with the expected magic bytes")]
    BadMagic,
    #[error("serialized FMU state belongs to model GUID {found}, not {expected}")]
    WrongModel { found: String, expected: String },
    #[error("serialized FMU state declares {declared} payload bytes but has {actual}")]
    Length { declared: u64, actual: usize },
    #[error("serialized FMU state fails its checksum (corrupted bytes)")]
    Checksum,
    #[error("serialized FMU state has {0} bytes after its payload's value")]
    Trailing(usize),
    #[error("serialized FMU state payload: {0}")]
    Payload(#[from] postcard::Error),
}

/// The envelope around `value` for the model `guid`.
pub fn seal<T: Serialize>(guid: &str, value: &T) -> Result<Vec<u8>, EnvelopeError> {
    let payload = postcard::to_allocvec(value)?;
    // A GUID is a few dozen bytes, far below u32::MAX.
    let guid_len = guid.len() as u32;
    let mut bytes = Vec::with_capacity(MAGIC.len() + 16 + guid.len() + payload.len());
    bytes.extend_from_slice(MAGIC);
    bytes.extend_from_slice(&guid_len.to_le_bytes());
    bytes.extend_from_slice(guid.as_bytes());
    bytes.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    let crc = checksum(&bytes, &payload);
    bytes.extend_from_slice(&crc.to_le_bytes());
    bytes.extend_from_slice(&payload);
    Ok(bytes)
}

/// The value inside `bytes`, checked to be whole, uncorrupted and of the model `guid`.
pub fn open<T: DeserializeOwned>(guid: &str, bytes: &[u8]) -> Result<T, EnvelopeError> {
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
    if found != guid.as_bytes() {
        return Err(EnvelopeError::WrongModel {
            found: String::from_utf8_lossy(found).into_owned(),
            expected: guid.to_owned(),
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
    let (value, trailing) = postcard::take_from_bytes(payload)?;
    if !trailing.is_empty() {
        return Err(EnvelopeError::Trailing(trailing.len()));
    }
    Ok(value)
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

    const GUID: &str = "{test-guid}";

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

    /// A checksum is no seal: bytes appended to a payload and checksummed again are refused
    /// by the payload's own end.
    #[test]
    fn bytes_after_the_value_are_rejected() {
        let payload = postcard::to_allocvec(&(1.5_f64, vec![1_i32, 2, 3], true)).unwrap();
        let mut longer = payload.clone();
        longer.push(0);
        let mut bytes = MAGIC.to_vec();
        bytes.extend_from_slice(&(GUID.len() as u32).to_le_bytes());
        bytes.extend_from_slice(GUID.as_bytes());
        bytes.extend_from_slice(&(longer.len() as u64).to_le_bytes());
        let crc = checksum(&bytes, &longer);
        bytes.extend_from_slice(&crc.to_le_bytes());
        bytes.extend_from_slice(&longer);
        let r = open::<(f64, Vec<i32>, bool)>(GUID, &bytes);
        assert!(matches!(r, Err(EnvelopeError::Trailing(1))), "{r:?}");
    }

    #[test]
    fn other_model_is_rejected() {
        let r = open::<(f64, Vec<i32>, bool)>("{other}", &sample());
        assert!(matches!(r, Err(EnvelopeError::WrongModel { .. })));
    }
}

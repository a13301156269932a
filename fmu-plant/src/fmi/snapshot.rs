//! FMU states (`fmi2GetFMUstate` and friends): an in-memory snapshot of an instance, and its
//! serialized form, which holds no pointers.
//!
//! Serialized layout, all numbers little-endian:
//!
//! | bytes | content |
//! |---|---|
//! | 8 | magic `b"AGVFMUS\0"` |
//! | 4 | format version (u32, currently 1) |
//! | 4 + n | GUID of the model description (u32 length, UTF-8) |
//! | 4 | FMI state code (u32) |
//! | 8 × 4 | time, start time, stop time (NaN if undefined), last successful time (f64) |
//! | 8 + m | model bytes (u64 length, then `CoSimModel::serialize`) |
//!
//! Deserialization checks the magic, version, GUID, state code and that the lengths add up
//! to exactly the given size, then lets the model check its own bytes.

use super::state::FmiState;
use super::vars::GUID;
use crate::model_api::CoSimModel;

const MAGIC: &[u8; 8] = b"AGVFMUS\0";
const VERSION: u32 = 1;

/// Everything that defines an instance's future behaviour (not its logger).
#[derive(Clone)]
pub struct Snapshot<M: CoSimModel> {
    pub model: M,
    pub state: FmiState,
    pub time: f64,
    pub start_time: f64,
    pub stop_time: Option<f64>,
    pub last_successful_time: f64,
}

impl<M: CoSimModel> Snapshot<M> {
    pub fn serialize(&self) -> Vec<u8> {
        let model = self.model.serialize();
        let mut b = Vec::with_capacity(64 + GUID.len() + model.len());
        b.extend_from_slice(MAGIC);
        b.extend_from_slice(&VERSION.to_le_bytes());
        b.extend_from_slice(&(GUID.len() as u32).to_le_bytes());
        b.extend_from_slice(GUID.as_bytes());
        b.extend_from_slice(&self.state.code().to_le_bytes());
        for x in [self.time, self.start_time, self.stop_time.unwrap_or(f64::NAN), self.last_successful_time] {
            b.extend_from_slice(&x.to_le_bytes());
        }
        b.extend_from_slice(&(model.len() as u64).to_le_bytes());
        b.extend_from_slice(&model);
        b
    }

    pub fn deserialize(bytes: &[u8]) -> Result<Self, String> {
        let mut r = Bytes(bytes);
        if r.take(8)? != MAGIC {
            return Err("not a serialized agv_plant FMU state (bad magic)".into());
        }
        let version = r.u32()?;
        if version != VERSION {
            return Err(format!("serialized FMU state has format version {version}, this FMU reads {VERSION}"));
        }
        let n = r.u32()? as usize;
        let guid = r.take(n)?;
        if guid != GUID.as_bytes() {
            return Err(format!(
                "serialized FMU state is from the model with GUID {:?}, this FMU is {GUID:?}",
                String::from_utf8_lossy(guid)
            ));
        }
        let code = r.u32()?;
        let state = FmiState::from_code(code).ok_or_else(|| format!("invalid FMI state code {code}"))?;
        let (time, start_time, stop, last_successful_time) = (r.f64()?, r.f64()?, r.f64()?, r.f64()?);
        let m = r.u64()?;
        let m = usize::try_from(m).map_err(|_| "model length too large".to_string())?;
        let model_bytes = r.take(m)?;
        if !r.0.is_empty() {
            return Err(format!("{} trailing bytes after the serialized FMU state", r.0.len()));
        }
        let mut model = M::new();
        model.deserialize(model_bytes)?;
        Ok(Snapshot {
            model,
            state,
            time,
            start_time,
            stop_time: if stop.is_nan() { None } else { Some(stop) },
            last_successful_time,
        })
    }
}

/// A cursor over the serialized bytes.
struct Bytes<'a>(&'a [u8]);

impl<'a> Bytes<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        if self.0.len() < n {
            return Err(format!("serialized FMU state is truncated ({} bytes left, {n} needed)", self.0.len()));
        }
        let (head, tail) = self.0.split_at(n);
        self.0 = tail;
        Ok(head)
    }
    fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.take(4)?.try_into().expect("4 bytes")))
    }
    fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.take(8)?.try_into().expect("8 bytes")))
    }
    fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_le_bytes(self.take(8)?.try_into().expect("8 bytes")))
    }
}

//! The model file: everything [`NeuralModel`] holds, in one self-describing file.
//!
//! Layout: the 8 bytes `MOSUMNN1`; a little-endian u64 `n` and `n` bytes of JSON (the format
//! version, the settings, the training clip's skeleton, feature layout, normalization, body frame
//! and feet, the training report and the model's sampling state); a little-endian u32 count of
//! weight records, each a little-endian u64 length and that many bytes of burnpack (burn's
//! record format, one per network).

use serde::{Deserialize, Serialize};

use crate::model::{Nets, SourceInfo};
use crate::train::TrainReport;
use crate::{ModelConfig, NeuralError, NeuralModel, ganimator, ingan, sinddm};

/// The first bytes of every model file.
pub const MAGIC: &[u8; 8] = b"MOSUMNN1";
/// The version of the JSON header.
pub const FORMAT_VERSION: u32 = 2;

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Header {
    format_version: u32,
    mosum_version: String,
    config: ModelConfig,
    source: SourceInfo,
    report: TrainReport,
    state: serde_json::Value,
}

impl NeuralModel {
    /// The model as the bytes of a model file.
    pub fn to_bytes(&self) -> Result<Vec<u8>, NeuralError> {
        let (state, records) = match &self.nets {
            Nets::Ingan(nets) => nets.parts()?,
            Nets::Sinddm(nets) => nets.parts()?,
            Nets::Ganimator(nets) => nets.parts()?,
        };
        let header = Header {
            format_version: FORMAT_VERSION,
            mosum_version: env!("CARGO_PKG_VERSION").to_string(),
            config: self.config.clone(),
            source: self.source.clone(),
            report: self.report.clone(),
            state,
        };
        let json = serde_json::to_vec(&header).map_err(|e| NeuralError::Format(e.to_string()))?;
        let mut out =
            Vec::with_capacity(json.len() + records.iter().map(Vec::len).sum::<usize>() + 64);
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&(json.len() as u64).to_le_bytes());
        out.extend_from_slice(&json);
        out.extend_from_slice(&(records.len() as u32).to_le_bytes());
        for record in &records {
            out.extend_from_slice(&(record.len() as u64).to_le_bytes());
            out.extend_from_slice(record);
        }
        Ok(out)
    }

    /// Reads a model from the bytes of a model file.
    pub fn from_bytes(bytes: &[u8]) -> Result<NeuralModel, NeuralError> {
        let mut reader = Reader { bytes, at: 0 };
        if reader.take(8)? != MAGIC {
            return Err(NeuralError::Format("it does not start with MOSUMNN1".into()));
        }
        let n = reader.u64()?;
        let header: Header = serde_json::from_slice(reader.take(n)?)
            .map_err(|e| NeuralError::Format(format!("header: {e}")))?;
        if header.format_version != FORMAT_VERSION {
            return Err(NeuralError::Format(format!(
                "format version {} (this build reads {FORMAT_VERSION})",
                header.format_version
            )));
        }
        header.config.validate()?;
        let count = u32::from_le_bytes(reader.array()?) as usize;
        let mut records = Vec::with_capacity(count.min(1024));
        for _ in 0..count {
            let len = reader.u64()?;
            records.push(reader.take(len)?.to_vec());
        }
        if reader.at != bytes.len() {
            return Err(NeuralError::Format(format!(
                "{} bytes after the last record",
                bytes.len() - reader.at
            )));
        }
        let channels = header.source.layout.num_channels();
        if header.source.channel_std.len() != channels
            || header.source.normalization.num_channels() != channels
        {
            return Err(NeuralError::Format(
                "the source statistics do not match the layout".into(),
            ));
        }
        let nets = match &header.config {
            ModelConfig::Ingan(c) => {
                Nets::Ingan(ingan::Trained::from_parts(channels, c, &records)?)
            }
            ModelConfig::Sinddm(c) => {
                Nets::Sinddm(sinddm::Trained::from_parts(channels, c, header.state, &records)?)
            }
            ModelConfig::Ganimator(c) => Nets::Ganimator(ganimator::Trained::from_parts(
                channels,
                c,
                header.state,
                &records,
            )?),
        };
        Ok(NeuralModel {
            config: header.config,
            source: header.source,
            report: header.report,
            nets,
        })
    }
}

struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: u64) -> Result<&'a [u8], NeuralError> {
        let n = usize::try_from(n).map_err(|_| NeuralError::Format("length too large".into()))?;
        let end = self.at.checked_add(n).filter(|&e| e <= self.bytes.len()).ok_or_else(|| {
            NeuralError::Format(format!("truncated at byte {} (needed {n} more)", self.at))
        })?;
        let slice = &self.bytes[self.at..end];
        self.at = end;
        Ok(slice)
    }

    fn array<const N: usize>(&mut self) -> Result<[u8; N], NeuralError> {
        let slice = self.take(N as u64)?;
        let mut out = [0u8; N];
        out.copy_from_slice(slice);
        Ok(out)
    }

    fn u64(&mut self) -> Result<u64, NeuralError> {
        Ok(u64::from_le_bytes(self.array()?))
    }
}

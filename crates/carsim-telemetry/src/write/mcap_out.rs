//! A chunked MCAP writer made for recording every physics step.
//!
//! Messages are framed straight into a [`Chunk`] buffer; a whole chunk is compressed with zstd
//! into a [`Sealed`] chunk on any thread (in a recording, by worker threads), and the
//! [`FileWriter`] writes sealed chunks in order. The mcap crate's writer compresses inside each
//! `write`, on the thread that frames the messages, and passes every record through several
//! counting and checksumming layers; on two cores that thread alone took longer than the race. The records themselves are the mcap crate's
//! (`mcap::records`, serialised with binrw), and the tests read the files back with the mcap
//! crate's readers.

use std::collections::BTreeMap;
use std::io::{self, Cursor, Write};

use binrw::{BinWrite, BinWriterExt};
use mcap::records::{self, op};

/// zstd's level for chunks. Negative levels are zstd's fast mode. Measured on a race's state
/// messages (43 MB of JSON, 2-core VM): level 1 gives 10.8 MB in 92 ms, −3 21.0 MB in 61 ms,
/// −10 24.4 MB in 51 ms, −20 24.7 MB in 43 ms; LZ4 at acceleration 8 gives 24.5 MB in 56 ms.
/// Compression is the largest part of a recording's cost, so the fast end wins.
pub(crate) const ZSTD_LEVEL: i32 = -20;

/// Uncompressed bytes at which a ghost's chunk is closed (the mcap crate's default size).
pub(crate) const CHUNK_BYTES: usize = 1 << 20;

/// Messages framed as MCAP message records, waiting to be compressed into a chunk.
#[derive(Default)]
pub(crate) struct Chunk {
    records: Vec<u8>,
    /// Per channel id: the log time and offset (within `records`) of each of its messages.
    index: Vec<Vec<(u64, u64)>>,
    start: u64,
    end: u64,
    count: u64,
}

impl Chunk {
    /// Bytes of records so far.
    pub(crate) fn len(&self) -> usize {
        self.records.len()
    }

    /// Whether it holds no message.
    pub(crate) fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// Appends a message on `channel` whose data `write` appends to the buffer it is given.
    pub(crate) fn message(
        &mut self,
        channel: u16,
        sequence: u32,
        log_time: u64,
        write: impl FnOnce(&mut Vec<u8>),
    ) {
        let offset = self.records.len();
        self.records.push(op::MESSAGE);
        self.records.extend_from_slice(&[0; 8]); // the length, known once the data is written
        self.records.extend_from_slice(&channel.to_le_bytes());
        self.records.extend_from_slice(&sequence.to_le_bytes());
        self.records.extend_from_slice(&log_time.to_le_bytes());
        self.records.extend_from_slice(&log_time.to_le_bytes()); // publish time
        write(&mut self.records);
        let length = (self.records.len() - offset - 9) as u64;
        self.records[offset + 1..offset + 9].copy_from_slice(&length.to_le_bytes());
        let channel = usize::from(channel);
        if self.index.len() <= channel {
            self.index.resize_with(channel + 1, Vec::new);
        }
        self.index[channel].push((log_time, offset as u64));
        if self.count == 0 {
            (self.start, self.end) = (log_time, log_time);
        } else {
            self.start = self.start.min(log_time);
            self.end = self.end.max(log_time);
        }
        self.count += 1;
    }

    /// Empties it, keeping its buffers.
    pub(crate) fn clear(&mut self) {
        self.records.clear();
        self.index.iter_mut().for_each(Vec::clear);
        self.count = 0;
    }
}

/// A zstd compressor at carsim's level.
pub(crate) fn compressor() -> io::Result<zstd::bulk::Compressor<'static>> {
    zstd::bulk::Compressor::new(ZSTD_LEVEL)
}

/// A chunk and its compressed records: made on any thread, written in order by the
/// [`FileWriter`]. Its buffers are kept for reuse.
#[derive(Default)]
pub(crate) struct Sealed {
    /// The messages, framed.
    pub(crate) chunk: Chunk,
    compressed: Vec<u8>,
    /// Whether the chunk is stored as it is (MCAP's compression "").
    stored: bool,
    crc: u32,
}

impl Sealed {
    /// Compresses its own chunk, or with no compressor keeps it as it is.
    pub(crate) fn seal(
        &mut self,
        compressor: Option<&mut zstd::bulk::Compressor<'_>>,
    ) -> io::Result<()> {
        let Some(compressor) = compressor else {
            self.crc = crc32fast::hash(&self.chunk.records);
            self.stored = true;
            return Ok(());
        };
        let chunk = std::mem::take(&mut self.chunk);
        let result = self.compress(&chunk, compressor);
        self.chunk = chunk;
        result
    }

    fn compress(
        &mut self,
        chunk: &Chunk,
        compressor: &mut zstd::bulk::Compressor<'_>,
    ) -> io::Result<()> {
        self.stored = false;
        self.crc = crc32fast::hash(&chunk.records);
        self.compressed.clear();
        self.compressed
            .reserve(zstd::zstd_safe::compress_bound(chunk.records.len()));
        compressor.compress_to_buffer(&chunk.records[..], &mut self.compressed)?;
        Ok(())
    }
}

/// Writes an MCAP file: the header, then schemas, channels, metadata and attachments in the
/// order they are added, then compressed chunks each followed by its message indexes, then a
/// summary with statistics and indexes. After an error nothing more should be written: the
/// callers stop at the first one.
pub(crate) struct FileWriter<W: Write> {
    out: W,
    position: u64,
    crc: crc32fast::Hasher,
    compressor: zstd::bulk::Compressor<'static>,
    sealed: Sealed,
    scratch: Vec<u8>,
    schemas: Vec<Vec<u8>>,
    channels: Vec<records::Channel>,
    chunk_indexes: Vec<records::ChunkIndex>,
    attachment_indexes: Vec<records::AttachmentIndex>,
    metadata_indexes: Vec<records::MetadataIndex>,
    stats: records::Statistics,
    /// Message bytes written so far, uncompressed: bounded by what the reader accepts.
    expanded: u64,
}

fn binrw_error(e: binrw::Error) -> io::Error {
    io::Error::other(e.to_string())
}

impl<W: Write> FileWriter<W> {
    /// Starts a file: the magic and the header record.
    pub(crate) fn new(out: W, profile: &str, library: &str) -> io::Result<Self> {
        let mut writer = FileWriter {
            out,
            position: 0,
            crc: crc32fast::Hasher::new(),
            compressor: compressor()?,
            sealed: Sealed::default(),
            scratch: Vec::new(),
            schemas: Vec::new(),
            channels: Vec::new(),
            chunk_indexes: Vec::new(),
            attachment_indexes: Vec::new(),
            metadata_indexes: Vec::new(),
            stats: records::Statistics::default(),
            expanded: 0,
        };
        writer.put(mcap::MAGIC)?;
        writer.record(
            op::HEADER,
            &records::Header {
                profile: profile.to_owned(),
                library: library.to_owned(),
            },
        )?;
        Ok(writer)
    }

    fn put(&mut self, bytes: &[u8]) -> io::Result<()> {
        self.out.write_all(bytes)?;
        self.crc.update(bytes);
        self.position += bytes.len() as u64;
        Ok(())
    }

    fn op_and_len(&mut self, opcode: u8, length: u64) -> io::Result<()> {
        self.put(&[opcode])?;
        self.put(&length.to_le_bytes())
    }

    /// Writes a record whose body binrw serialises; returns its offset in the file.
    fn record<T>(&mut self, opcode: u8, body: &T) -> io::Result<u64>
    where
        T: for<'a> BinWrite<Args<'a> = ()>,
    {
        let start = self.position;
        let mut scratch = std::mem::take(&mut self.scratch);
        scratch.clear();
        Cursor::new(&mut scratch)
            .write_le(body)
            .map_err(binrw_error)?;
        self.op_and_len(opcode, scratch.len() as u64)?;
        self.put(&scratch)?;
        self.scratch = scratch;
        Ok(start)
    }

    fn put_string(&mut self, s: &str) -> io::Result<()> {
        self.put(&(s.len() as u32).to_le_bytes())?;
        self.put(s.as_bytes())
    }

    /// Adds a schema; returns its id.
    pub(crate) fn schema(&mut self, name: &str, encoding: &str, data: &[u8]) -> io::Result<u16> {
        // Schema id 0 means "no schema": ids start at 1.
        let id = u16::try_from(self.schemas.len() + 1)
            .map_err(|_| io::Error::other("too many schemas"))?;
        let mut body = Vec::new();
        body.extend_from_slice(&id.to_le_bytes());
        for s in [name, encoding] {
            body.extend_from_slice(&(s.len() as u32).to_le_bytes());
            body.extend_from_slice(s.as_bytes());
        }
        body.extend_from_slice(&(data.len() as u32).to_le_bytes());
        body.extend_from_slice(data);
        self.op_and_len(op::SCHEMA, body.len() as u64)?;
        self.put(&body)?;
        self.schemas.push(body);
        Ok(id)
    }

    /// Adds a channel; returns its id.
    pub(crate) fn channel(
        &mut self,
        schema: u16,
        topic: &str,
        encoding: &str,
        metadata: &BTreeMap<String, String>,
    ) -> io::Result<u16> {
        let id = u16::try_from(self.channels.len())
            .map_err(|_| io::Error::other("too many channels"))?;
        let channel = records::Channel {
            id,
            schema_id: schema,
            topic: topic.to_owned(),
            message_encoding: encoding.to_owned(),
            metadata: metadata.clone(),
        };
        self.record(op::CHANNEL, &channel)?;
        self.channels.push(channel);
        Ok(id)
    }

    /// Adds a metadata record.
    pub(crate) fn metadata(&mut self, metadata: &records::Metadata) -> io::Result<()> {
        let offset = self.record(op::METADATA, metadata)?;
        self.metadata_indexes.push(records::MetadataIndex {
            offset,
            length: self.position - offset,
            name: metadata.name.clone(),
        });
        Ok(())
    }

    /// Adds an attachment (log and creation time 0).
    pub(crate) fn attachment(
        &mut self,
        name: &str,
        media_type: &str,
        data: &[u8],
    ) -> io::Result<()> {
        let offset = self.position;
        let length = 8 + 8 + 4 + name.len() + 4 + media_type.len() + 8 + data.len() + 4;
        self.op_and_len(op::ATTACHMENT, length as u64)?;
        // The attachment's own CRC covers its fields up to the data, inclusive.
        let mut fields = Vec::with_capacity(length);
        fields.extend_from_slice(&0u64.to_le_bytes());
        fields.extend_from_slice(&0u64.to_le_bytes());
        for s in [name, media_type] {
            fields.extend_from_slice(&(s.len() as u32).to_le_bytes());
            fields.extend_from_slice(s.as_bytes());
        }
        fields.extend_from_slice(&(data.len() as u64).to_le_bytes());
        fields.extend_from_slice(data);
        let crc = crc32fast::hash(&fields);
        self.put(&fields)?;
        self.put(&crc.to_le_bytes())?;
        self.attachment_indexes.push(records::AttachmentIndex {
            offset,
            length: self.position - offset,
            log_time: 0,
            create_time: 0,
            data_size: data.len() as u64,
            name: name.to_owned(),
            media_type: media_type.to_owned(),
        });
        self.stats.attachment_count += 1;
        Ok(())
    }

    /// Compresses `chunk` and writes it, followed by its message indexes.
    pub(crate) fn chunk(&mut self, chunk: &Chunk) -> io::Result<()> {
        let mut sealed = std::mem::take(&mut self.sealed);
        let result = sealed
            .compress(chunk, &mut self.compressor)
            .and_then(|()| self.sealed_chunk(&sealed, chunk));
        self.sealed = sealed;
        result
    }

    /// Writes a chunk compressed by [`Sealed::seal`], followed by its message indexes.
    pub(crate) fn sealed(&mut self, sealed: &Sealed) -> io::Result<()> {
        self.sealed_chunk(sealed, &sealed.chunk)
    }

    fn sealed_chunk(&mut self, sealed: &Sealed, chunk: &Chunk) -> io::Result<()> {
        if chunk.is_empty() {
            return Ok(());
        }
        // One limit for writer and reader: never write what cannot be read back.
        self.expanded += chunk.records.len() as u64;
        if self.expanded > crate::read::reader::MAX_MESSAGE_BYTES {
            return Err(io::Error::other(format!(
                "the recording reached {} GiB of messages, the most carsim reads back; it \
                 stops here",
                crate::read::reader::MAX_MESSAGE_BYTES >> 30
            )));
        }
        let (compressed, compression) = if sealed.stored {
            (&chunk.records, "")
        } else {
            (&sealed.compressed, "zstd")
        };
        let chunk_start = self.position;
        let length = 8 + 8 + 8 + 4 + 4 + compression.len() + 8 + compressed.len();
        self.op_and_len(op::CHUNK, length as u64)?;
        self.put(&chunk.start.to_le_bytes())?;
        self.put(&chunk.end.to_le_bytes())?;
        self.put(&(chunk.records.len() as u64).to_le_bytes())?;
        self.put(&sealed.crc.to_le_bytes())?;
        self.put_string(compression)?;
        self.put(&(compressed.len() as u64).to_le_bytes())?;
        self.put(compressed)?;
        let chunk_length = self.position - chunk_start;
        let index_start = self.position;
        let mut offsets = BTreeMap::new();
        let mut entries = std::mem::take(&mut self.scratch);
        for (channel, messages) in chunk.index.iter().enumerate() {
            if messages.is_empty() {
                continue;
            }
            let channel = channel as u16;
            offsets.insert(channel, self.position);
            entries.clear();
            entries.extend_from_slice(&channel.to_le_bytes());
            entries.extend_from_slice(&(messages.len() as u32 * 16).to_le_bytes());
            for (log_time, offset) in messages {
                entries.extend_from_slice(&log_time.to_le_bytes());
                entries.extend_from_slice(&offset.to_le_bytes());
            }
            self.op_and_len(op::MESSAGE_INDEX, entries.len() as u64)?;
            self.put(&entries)?;
            *self
                .stats
                .channel_message_counts
                .entry(channel)
                .or_default() += messages.len() as u64;
        }
        self.scratch = entries;
        self.chunk_indexes.push(records::ChunkIndex {
            message_start_time: chunk.start,
            message_end_time: chunk.end,
            chunk_start_offset: chunk_start,
            chunk_length,
            message_index_offsets: offsets,
            message_index_length: self.position - index_start,
            compression: compression.to_owned(),
            compressed_size: compressed.len() as u64,
            uncompressed_size: chunk.records.len() as u64,
        });
        let stats = &mut self.stats;
        if stats.message_count == 0 {
            (stats.message_start_time, stats.message_end_time) = (chunk.start, chunk.end);
        } else {
            stats.message_start_time = stats.message_start_time.min(chunk.start);
            stats.message_end_time = stats.message_end_time.max(chunk.end);
        }
        stats.message_count += chunk.count;
        stats.chunk_count += 1;
        Ok(())
    }

    /// Ends the data section and writes the summary, the footer and the closing magic.
    pub(crate) fn finish(mut self) -> io::Result<W> {
        let data_section_crc = self.crc.clone().finalize();
        self.record(op::DATA_END, &records::DataEnd { data_section_crc })?;
        // The summary has a CRC of its own, from its start through the footer's offsets.
        self.crc = crc32fast::Hasher::new();
        let summary_start = self.position;
        let mut groups = Vec::new();
        let schemas = std::mem::take(&mut self.schemas);
        let group = self.position;
        for body in &schemas {
            self.op_and_len(op::SCHEMA, body.len() as u64)?;
            self.put(body)?;
        }
        groups.push((op::SCHEMA, group));
        let channels = std::mem::take(&mut self.channels);
        let group = self.position;
        for channel in &channels {
            self.record(op::CHANNEL, channel)?;
        }
        groups.push((op::CHANNEL, group));
        let mut stats = std::mem::take(&mut self.stats);
        stats.schema_count = schemas.len() as u16;
        stats.channel_count = channels.len() as u32;
        stats.metadata_count = self.metadata_indexes.len() as u32;
        let group = self.record(op::STATISTICS, &stats)?;
        groups.push((op::STATISTICS, group));
        let group = self.position;
        for index in std::mem::take(&mut self.chunk_indexes) {
            self.record(op::CHUNK_INDEX, &index)?;
        }
        groups.push((op::CHUNK_INDEX, group));
        let group = self.position;
        for index in std::mem::take(&mut self.attachment_indexes) {
            self.record(op::ATTACHMENT_INDEX, &index)?;
        }
        groups.push((op::ATTACHMENT_INDEX, group));
        let group = self.position;
        for index in std::mem::take(&mut self.metadata_indexes) {
            self.record(op::METADATA_INDEX, &index)?;
        }
        groups.push((op::METADATA_INDEX, group));
        // Each group ends where the next begins; empty groups get no offset record.
        let summary_offset_start = self.position;
        let ends: Vec<u64> = groups
            .iter()
            .skip(1)
            .map(|g| g.1)
            .chain([summary_offset_start])
            .collect();
        for (&(group_opcode, group_start), end) in groups.iter().zip(ends) {
            if end > group_start {
                let offset = records::SummaryOffset {
                    group_opcode,
                    group_start,
                    group_length: end - group_start,
                };
                self.record(op::SUMMARY_OFFSET, &offset)?;
            }
        }
        self.op_and_len(op::FOOTER, 8 + 8 + 4)?;
        self.put(&summary_start.to_le_bytes())?;
        self.put(&summary_offset_start.to_le_bytes())?;
        let summary_crc = self.crc.clone().finalize();
        self.put(&summary_crc.to_le_bytes())?;
        self.put(mcap::MAGIC)?;
        self.out.flush()?;
        Ok(self.out)
    }
}

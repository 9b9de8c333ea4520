//! Errors of the ASTERIX codec.
//!
//! Every decode error carries the byte offset (from the start of the datagram or file the
//! decoder was given) and, where known, the category, FRN and item, so a caller can report the
//! place and skip the rest of the block.

use thiserror::Error;

/// An error met while framing or decoding ASTERIX data.
///
/// After any of these the rest of the current data block is skipped: without a valid length
/// for the failing item there is no way to find the next record. Framing errors
/// ([`DecodeError::TruncatedBlockHeader`], [`DecodeError::BlockLengthTooShort`],
/// [`DecodeError::BlockLengthExceedsData`]) end the datagram.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum DecodeError {
    /// Fewer than 3 bytes left where a data block header (CAT, LEN) was expected.
    #[error("byte {offset}: truncated data block header ({available} of 3 bytes)")]
    TruncatedBlockHeader {
        /// Offset of the header.
        offset: usize,
        /// Bytes left.
        available: usize,
    },
    /// LEN is below the 3-byte header.
    #[error("byte {offset}: CAT{category:03} block LEN {len} is shorter than its own header")]
    BlockLengthTooShort {
        /// Offset of the block.
        offset: usize,
        /// Category octet.
        category: u8,
        /// LEN field.
        len: usize,
    },
    /// LEN is larger than the data left.
    #[error("byte {offset}: CAT{category:03} block LEN {len} exceeds the {available} bytes left")]
    BlockLengthExceedsData {
        /// Offset of the block.
        offset: usize,
        /// Category octet.
        category: u8,
        /// LEN field.
        len: usize,
        /// Bytes from the block start to the end of the data.
        available: usize,
    },
    /// The FSPEC's FX chain runs past the end of the block.
    #[error("byte {offset}: CAT{category:03} record FSPEC runs past the end of the block")]
    FspecOverrun {
        /// Offset of the record.
        offset: usize,
        /// Category.
        category: u8,
    },
    /// The FSPEC is longer than any UAP of this category allows.
    #[error(
        "byte {offset}: CAT{category:03} FSPEC sets FRN {frn}, which is not defined in the UAP"
    )]
    UndefinedFrn {
        /// Offset of the record.
        offset: usize,
        /// Category.
        category: u8,
        /// Field reference number.
        frn: usize,
    },
    /// An item's structure runs past the end of the block.
    #[error(
        "byte {offset}: CAT{category:03} FRN {frn} ({item}) needs {needed} bytes, {available} left in the block"
    )]
    ItemOverrun {
        /// Offset of the item.
        offset: usize,
        /// Category.
        category: u8,
        /// Field reference number.
        frn: usize,
        /// Item name, e.g. `I048/040`.
        item: &'static str,
        /// Bytes the item needs (at least).
        needed: usize,
        /// Bytes left in the block.
        available: usize,
    },
    /// An explicit-length item (SP, RE) whose length octet is zero.
    #[error("byte {offset}: CAT{category:03} FRN {frn} ({item}) has explicit length 0")]
    ZeroExplicitLength {
        /// Offset of the item.
        offset: usize,
        /// Category.
        category: u8,
        /// Field reference number.
        frn: usize,
        /// Item name.
        item: &'static str,
    },
    /// A compound item flags a subfield its definition does not have.
    #[error(
        "byte {offset}: CAT{category:03} FRN {frn} ({item}) flags undefined subfield {subfield}"
    )]
    UndefinedSubfield {
        /// Offset of the item.
        offset: usize,
        /// Category.
        category: u8,
        /// Field reference number.
        frn: usize,
        /// Item name.
        item: &'static str,
        /// Subfield number (1-based).
        subfield: usize,
    },
    /// A record with an empty FSPEC (no item at all).
    #[error("byte {offset}: CAT{category:03} record with an empty FSPEC")]
    EmptyRecord {
        /// Offset of the record.
        offset: usize,
        /// Category.
        category: u8,
    },
    /// An item whose bytes are structurally valid but whose content is not.
    #[error("byte {offset}: CAT{category:03} FRN {frn} ({item}): {reason}")]
    InvalidItem {
        /// Offset of the item.
        offset: usize,
        /// Category.
        category: u8,
        /// Field reference number.
        frn: usize,
        /// Item name.
        item: &'static str,
        /// What is wrong.
        reason: &'static str,
    },
}

impl DecodeError {
    /// Byte offset the error refers to.
    pub fn offset(&self) -> usize {
        match self {
            DecodeError::TruncatedBlockHeader { offset, .. }
            | DecodeError::BlockLengthTooShort { offset, .. }
            | DecodeError::BlockLengthExceedsData { offset, .. }
            | DecodeError::FspecOverrun { offset, .. }
            | DecodeError::UndefinedFrn { offset, .. }
            | DecodeError::ItemOverrun { offset, .. }
            | DecodeError::ZeroExplicitLength { offset, .. }
            | DecodeError::UndefinedSubfield { offset, .. }
            | DecodeError::EmptyRecord { offset, .. }
            | DecodeError::InvalidItem { offset, .. } => *offset,
        }
    }

    /// Short machine-readable kind, used for counting errors by reason.
    pub fn kind(&self) -> &'static str {
        match self {
            DecodeError::TruncatedBlockHeader { .. } => "truncated_block_header",
            DecodeError::BlockLengthTooShort { .. } => "block_length_too_short",
            DecodeError::BlockLengthExceedsData { .. } => "block_length_exceeds_data",
            DecodeError::FspecOverrun { .. } => "fspec_overrun",
            DecodeError::UndefinedFrn { .. } => "undefined_frn",
            DecodeError::ItemOverrun { .. } => "item_overrun",
            DecodeError::ZeroExplicitLength { .. } => "zero_explicit_length",
            DecodeError::UndefinedSubfield { .. } => "undefined_subfield",
            DecodeError::EmptyRecord { .. } => "empty_record",
            DecodeError::InvalidItem { .. } => "invalid_item",
        }
    }
}

/// A value an encoder cannot represent in its item.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum EncodeError {
    /// The value is outside the range the item's bits can carry.
    #[error("{item} {field}: {value} is outside the encodable range [{min}, {max}]")]
    OutOfRange {
        /// Item name.
        item: &'static str,
        /// Field name.
        field: &'static str,
        /// Offending value (in the field's SI unit).
        value: f64,
        /// Smallest encodable value.
        min: f64,
        /// Largest encodable value.
        max: f64,
    },
    /// NaN or infinite input.
    #[error("{item} {field}: value is not finite")]
    NotFinite {
        /// Item name.
        item: &'static str,
        /// Field name.
        field: &'static str,
    },
    /// A raw item whose bytes do not match its structure, or an FRN outside the UAP.
    #[error("{item}: {reason}")]
    BadRawItem {
        /// Item name.
        item: &'static str,
        /// What is wrong.
        reason: &'static str,
    },
    /// A data block longer than the 16-bit LEN field allows.
    #[error("CAT{category:03} data block of {len} bytes exceeds 65535")]
    BlockTooLong {
        /// Category.
        category: u8,
        /// Length it would have.
        len: usize,
    },
}

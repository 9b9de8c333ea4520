//! Data blocks, records, FSPEC and the structure of items (ASTERIX Part 1).
//!
//! A datagram holds one or more *data blocks*: `CAT` (1 octet), `LEN` (2 octets, big-endian,
//! the whole block including these 3), then records. A record is an FSPEC (octets whose LSB,
//! FX, says another octet follows; the 7 other bits flag, MSB first, the presence of the items
//! with field reference numbers 1, 2, …) followed by the present items in FRN order.
//!
//! The length of an item follows from its structure alone:
//! fixed; extended (octets chained by FX); repetitive (a REP octet, then REP fixed-size
//! elements); repetitive-FX (I048/030); compound (a primary subfield chained by FX, then the
//! subfields it flags); explicit (a length octet counting itself: SP and RE). So every item of a
//! category's UAP can be skipped even when it is not decoded, which is what [`Records`] does.
//!
//! This layer is sans-io: it works on byte slices and never allocates.
//!
//! ```
//! use survfuse_asterix::framing::Blocks;
//! // one CAT034 block with one record: FSPEC 0xC0 (I010, I000), SAC 1 SIC 2, message type 1
//! let data = [34, 0, 7, 0xC0, 1, 2, 1];
//! let block = Blocks::new(&data).next().unwrap().unwrap();
//! assert_eq!(block.category, 34);
//! let record = block.records().unwrap().next().unwrap().unwrap();
//! assert_eq!(record.items().count(), 2);
//! ```

use super::error::DecodeError;

/// How the length of an item (or of a compound subfield) is determined.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// A fixed number of octets.
    Fixed(usize),
    /// Octets chained by the FX bit (LSB of each octet); at least one.
    Extended,
    /// One REP octet, then REP elements of the given octet size.
    Repetitive(usize),
    /// Elements of one octet chained by FX (I048/030): structurally the same as `Extended`.
    RepetitiveFx,
    /// Elements of the given octet size chained by the FX bit of each element's last octet
    /// (I062/510).
    RepetitiveFxN(usize),
    /// A primary subfield (FX-chained presence bits, 7 per octet) followed by the flagged
    /// subfields; `None` marks an unused subfield position.
    Compound(&'static [Option<Format>]),
    /// A length octet counting itself, then the data (SP, RE).
    Explicit,
}

/// One entry of a User Application Profile.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ItemDef {
    /// Item name, `I<cat>/<item>`, e.g. `I048/040`, or `I048/SP`.
    pub name: &'static str,
    /// Its structure.
    pub format: Format,
}

/// A User Application Profile: entry `i` is FRN `i + 1`; `None` is a spare FRN.
pub type Uap = [Option<ItemDef>];

/// Why an item's length could not be determined.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum LenError {
    /// At least this many bytes are needed.
    Short(usize),
    /// Explicit length octet of zero.
    ZeroExplicit,
    /// A compound item flags a subfield its definition does not have (1-based).
    UndefinedSubfield(usize),
}

impl LenError {
    /// The decoding error of item `frn` (`item`) at `offset`, `available` bytes left.
    fn at(
        self,
        offset: usize,
        category: u8,
        frn: usize,
        item: &'static str,
        available: usize,
    ) -> DecodeError {
        match self {
            LenError::Short(needed) => DecodeError::ItemOverrun {
                offset,
                category,
                frn,
                item,
                needed,
                available,
            },
            LenError::ZeroExplicit => DecodeError::ZeroExplicitLength {
                offset,
                category,
                frn,
                item,
            },
            LenError::UndefinedSubfield(subfield) => DecodeError::UndefinedSubfield {
                offset,
                category,
                frn,
                item,
                subfield,
            },
        }
    }
}

/// Length in octets of an item of `format` at the start of `data`.
#[inline]
pub(crate) fn item_len(format: Format, data: &[u8]) -> Result<usize, LenError> {
    match format {
        Format::Fixed(n) => {
            if data.len() >= n {
                Ok(n)
            } else {
                Err(LenError::Short(n))
            }
        }
        Format::Extended | Format::RepetitiveFx => fx_chain_len(data),
        Format::RepetitiveFxN(size) => {
            let size = size.max(1);
            let mut pos = 0;
            loop {
                let last = pos + size - 1;
                let Some(&octet) = data.get(last) else {
                    return Err(LenError::Short(last + 1));
                };
                pos += size;
                if octet & 1 == 0 {
                    return Ok(pos);
                }
            }
        }
        Format::Repetitive(size) => {
            let rep = *data.first().ok_or(LenError::Short(1))? as usize;
            let n = 1 + rep * size;
            if data.len() >= n {
                Ok(n)
            } else {
                Err(LenError::Short(n))
            }
        }
        Format::Explicit => {
            let n = *data.first().ok_or(LenError::Short(1))? as usize;
            if n == 0 {
                Err(LenError::ZeroExplicit)
            } else if data.len() >= n {
                Ok(n)
            } else {
                Err(LenError::Short(n))
            }
        }
        Format::Compound(subs) => {
            let primary = fx_chain_len(data)?;
            let mut pos = primary;
            for (octet_index, &octet) in data[..primary].iter().enumerate() {
                // the flagged subfields only, MSB first (the FX bit masked out)
                let mut bits = octet & 0xFE;
                while bits != 0 {
                    let bit = bits.leading_zeros() as usize;
                    bits &= !(0x80u8 >> bit);
                    let sub = octet_index * 7 + bit;
                    // A flagged subfield the definition does not have: its length is unknown.
                    let Some(Some(sub_format)) = subs.get(sub) else {
                        return Err(LenError::UndefinedSubfield(sub + 1));
                    };
                    // `pos` never passes the end: every length added was checked
                    let n = match *sub_format {
                        Format::Fixed(n) if data.len() - pos >= n => n,
                        Format::Fixed(n) => return Err(LenError::Short(pos.saturating_add(n))),
                        format => match item_len(format, &data[pos..]) {
                            Ok(n) => n,
                            Err(LenError::Short(n)) => {
                                return Err(LenError::Short(pos.saturating_add(n)));
                            }
                            Err(e) => return Err(e),
                        },
                    };
                    pos += n;
                }
            }
            Ok(pos)
        }
    }
}

/// Length of an FX-chained sequence of octets.
#[inline]
fn fx_chain_len(data: &[u8]) -> Result<usize, LenError> {
    for (i, b) in data.iter().enumerate() {
        if b & 1 == 0 {
            return Ok(i + 1);
        }
    }
    Err(LenError::Short(data.len() + 1))
}

/// Iterator over the data blocks of a datagram or a file of concatenated blocks.
///
/// Stops after the first framing error, since LEN can no longer be trusted.
#[derive(Debug, Clone)]
pub struct Blocks<'a> {
    at: Cursor<'a>,
}

/// A place in a byte slice being walked by an iterator that stops after its first error.
#[derive(Debug, Clone)]
struct Cursor<'a> {
    data: &'a [u8],
    pos: usize,
    base: usize,
    done: bool,
}

impl<'a> Cursor<'a> {
    fn new(data: &'a [u8], base: usize) -> Self {
        Cursor {
            data,
            pos: 0,
            base,
            done: false,
        }
    }

    /// The bytes from the position on, and their offset, unless done or at the end.
    #[inline]
    fn rest(&self) -> Option<(&'a [u8], usize)> {
        let rest = self
            .data
            .get(self.pos..)
            .filter(|r| !self.done && !r.is_empty())?;
        Some((rest, self.base + self.pos))
    }

    /// Steps over `len` bytes, or stops for good.
    #[inline]
    fn step(&mut self, len: Option<usize>) {
        match len {
            Some(len) => self.pos += len,
            None => self.done = true,
        }
    }
}

impl<'a> Blocks<'a> {
    /// Blocks of `data`; offsets are reported from the start of `data`.
    pub fn new(data: &'a [u8]) -> Self {
        Self::with_base(data, 0)
    }

    /// Blocks of `data`, reporting offsets as `base + position in data`.
    pub fn with_base(data: &'a [u8], base: usize) -> Self {
        Blocks {
            at: Cursor::new(data, base),
        }
    }

    /// Position (relative to `data`) of the next block to be read.
    pub fn position(&self) -> usize {
        self.at.pos
    }
}

impl<'a> Iterator for Blocks<'a> {
    type Item = Result<Block<'a>, DecodeError>;

    fn next(&mut self) -> Option<Self::Item> {
        let (rest, offset) = self.at.rest()?;
        let block = block_at(rest, offset);
        self.at.step(block.as_ref().ok().map(|b| b.bytes.len()));
        Some(block)
    }
}

/// The data block at the start of `rest` (at `offset`), and its length.
fn block_at(rest: &[u8], offset: usize) -> Result<Block<'_>, DecodeError> {
    let (category, len) = match rest {
        [cat, hi, lo, ..] => (*cat, u16::from_be_bytes([*hi, *lo]) as usize),
        _ => {
            return Err(DecodeError::TruncatedBlockHeader {
                offset,
                available: rest.len(),
            });
        }
    };
    if len < 3 {
        return Err(DecodeError::BlockLengthTooShort {
            offset,
            category,
            len,
        });
    }
    let Some(bytes) = rest.get(..len) else {
        return Err(DecodeError::BlockLengthExceedsData {
            offset,
            category,
            len,
            available: rest.len(),
        });
    };
    Ok(Block {
        category,
        offset,
        bytes,
    })
}

/// One data block.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Block<'a> {
    /// Category octet.
    pub category: u8,
    /// Offset of the block's first byte.
    pub offset: usize,
    /// The whole block, header included.
    pub bytes: &'a [u8],
}

impl<'a> Block<'a> {
    /// The records of this block, or `None` if the category has no UAP here.
    pub fn records(&self) -> Option<Records<'a>> {
        let uap = super::uap_for(self.category)?;
        // CAT001 chooses its UAP per record (plot or track): `Records` looks each one up.
        Some(Records::new(
            self.category,
            uap,
            &self.bytes[3..],
            self.offset + 3,
        ))
    }

    /// The record area (after CAT and LEN).
    pub fn payload(&self) -> &'a [u8] {
        &self.bytes[3..]
    }
}

/// Iterator over the records of a block; stops after the first error.
#[derive(Debug, Clone)]
pub struct Records<'a> {
    category: u8,
    uap: &'static Uap,
    at: Cursor<'a>,
}

impl<'a> Records<'a> {
    /// Records of `category` in `data` (a block payload), reporting offsets from `base`.
    pub fn new(category: u8, uap: &'static Uap, data: &'a [u8], base: usize) -> Self {
        Records {
            category,
            uap,
            at: Cursor::new(data, base),
        }
    }

    /// Bytes of the block not consumed by records yet.
    pub fn remaining(&self) -> usize {
        self.at.data.len() - self.at.pos
    }
}

impl<'a> Iterator for Records<'a> {
    type Item = Result<RawRecord<'a>, DecodeError>;

    fn next(&mut self) -> Option<Self::Item> {
        let (rest, offset) = self.at.rest()?;
        let uap = super::uap_for_record(self.category, rest).unwrap_or(self.uap);
        let record = RawRecord::parse(self.category, uap, rest, offset);
        self.at.step(record.as_ref().ok().map(|r| r.bytes.len()));
        Some(record)
    }
}

/// A record whose structure has been checked: every present item's extent is known.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RawRecord<'a> {
    /// Category.
    pub category: u8,
    /// Offset of the record's first byte.
    pub offset: usize,
    /// The record: FSPEC and items.
    pub bytes: &'a [u8],
    fspec_len: usize,
    uap: &'static Uap,
}

impl<'a> RawRecord<'a> {
    /// Checks the structure of the record at the start of `data` (the rest of a block).
    pub fn parse(
        category: u8,
        uap: &'static Uap,
        data: &'a [u8],
        offset: usize,
    ) -> Result<Self, DecodeError> {
        let (len, fspec_len) = walk_record(category, uap, data, offset, |_, _, _, _| Ok(()))?;
        Ok(RawRecord {
            category,
            offset,
            bytes: &data[..len],
            fspec_len,
            uap,
        })
    }

    /// The FSPEC octets.
    pub fn fspec(&self) -> &'a [u8] {
        &self.bytes[..self.fspec_len]
    }

    /// The present items in FRN order.
    pub fn items(&self) -> RawItems<'a> {
        RawItems {
            frns: FspecBits::new(&self.bytes[..self.fspec_len]),
            data: self.bytes,
            pos: self.fspec_len,
            offset: self.offset,
            uap: self.uap,
        }
    }
}

/// Walks the record at the start of `data` once: checks the FSPEC and the structure of
/// every present item, calling `item(frn, def, offset, bytes)` for each in FRN order.
/// Returns the record's length and its FSPEC's length.
#[inline]
pub fn walk_record<'a>(
    category: u8,
    uap: &'static Uap,
    data: &'a [u8],
    offset: usize,
    mut item: impl FnMut(usize, &'static ItemDef, usize, &'a [u8]) -> Result<(), DecodeError>,
) -> Result<(usize, usize), DecodeError> {
    let fspec_len =
        fx_chain_len(data).map_err(|_| DecodeError::FspecOverrun { offset, category })?;
    let fspec = &data[..fspec_len];
    let mut pos = fspec_len;
    let mut any = false;
    for (octet_index, &octet) in fspec.iter().enumerate() {
        let mut bits = octet & 0xFE;
        let first = octet_index * 7;
        any |= bits != 0;
        while bits != 0 {
            let lz = bits.leading_zeros() as usize;
            bits &= !(0x80u8 >> lz);
            let frn = first + lz + 1;
            let Some(Some(def)) = uap.get(first + lz) else {
                return Err(DecodeError::UndefinedFrn {
                    offset,
                    category,
                    frn,
                });
            };
            let rest = &data[pos..];
            let n = match def.format {
                Format::Fixed(n) if rest.len() >= n => n,
                format => item_len(format, rest)
                    .map_err(|e| e.at(offset + pos, category, frn, def.name, rest.len()))?,
            };
            item(frn, def, offset + pos, &rest[..n])?;
            pos += n;
        }
    }
    if !any {
        return Err(DecodeError::EmptyRecord { offset, category });
    }
    Ok((pos, fspec_len))
}

/// One present item of a [`RawRecord`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RawItemRef<'a> {
    /// Field reference number (1-based).
    pub frn: usize,
    /// Its UAP entry.
    pub def: &'static ItemDef,
    /// Offset of the item's first byte.
    pub offset: usize,
    /// The item's bytes.
    pub bytes: &'a [u8],
}

/// Iterator over the items of a checked record.
#[derive(Debug, Clone)]
pub struct RawItems<'a> {
    frns: FspecBits<'a>,
    data: &'a [u8],
    pos: usize,
    offset: usize,
    uap: &'static Uap,
}

impl<'a> Iterator for RawItems<'a> {
    type Item = RawItemRef<'a>;

    fn next(&mut self) -> Option<Self::Item> {
        let frn = self.frns.next()?;
        // The record was checked by `RawRecord::parse`; these lookups cannot fail, but a
        // failure ends the iteration instead of panicking.
        let def = self.uap.get(frn - 1)?.as_ref()?;
        let rest = self.data.get(self.pos..)?;
        let n = item_len(def.format, rest).ok()?;
        let item = RawItemRef {
            frn,
            def,
            offset: self.offset + self.pos,
            bytes: rest.get(..n)?,
        };
        self.pos += n;
        Some(item)
    }
}

/// The FRNs flagged by an FSPEC, in increasing order.
#[derive(Debug, Clone)]
pub struct FspecBits<'a> {
    fspec: &'a [u8],
    index: usize,
}

impl<'a> FspecBits<'a> {
    /// FRNs of `fspec`.
    pub fn new(fspec: &'a [u8]) -> Self {
        FspecBits { fspec, index: 0 }
    }
}

impl Iterator for FspecBits<'_> {
    type Item = usize;

    fn next(&mut self) -> Option<usize> {
        loop {
            let octet = *self.fspec.get(self.index / 7)?;
            let bit = self.index % 7;
            self.index += 1;
            if octet & (0x80 >> bit) != 0 {
                return Some(self.index);
            }
        }
    }
}

/// Builds the shortest FSPEC flagging `frns` (sorted or not).
pub fn build_fspec(frns: impl IntoIterator<Item = usize>, out: &mut Vec<u8>) {
    let mut octets = [0u8; 16];
    let mut n = 0;
    for frn in frns {
        if frn == 0 || frn > 16 * 7 {
            continue;
        }
        let i = (frn - 1) / 7;
        octets[i] |= 0x80 >> ((frn - 1) % 7);
        n = n.max(i + 1);
    }
    for (i, o) in octets[..n].iter().enumerate() {
        out.push(if i + 1 < n { o | 1 } else { *o });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fspec_bits_walk_fx_chain() {
        // FRN 1 and 2 in the first octet (FX set), FRN 8 and 14 in the second
        let fspec = [0b1100_0001, 0b1000_0010];
        assert_eq!(
            FspecBits::new(&fspec).collect::<Vec<_>>(),
            vec![1, 2, 8, 14]
        );
        let mut out = Vec::new();
        build_fspec([14, 1, 8, 2], &mut out);
        assert_eq!(out, vec![0b1100_0001, 0b1000_0010]);
    }

    #[test]
    fn item_lengths_by_structure() {
        assert_eq!(item_len(Format::Fixed(2), &[1, 2, 3]), Ok(2));
        assert_eq!(item_len(Format::Fixed(4), &[1, 2]), Err(LenError::Short(4)));
        assert_eq!(item_len(Format::Extended, &[1, 1, 0, 9]), Ok(3));
        assert_eq!(item_len(Format::Extended, &[1, 1]), Err(LenError::Short(3)));
        assert_eq!(item_len(Format::Repetitive(8), &[2; 17]), Ok(17));
        assert_eq!(
            item_len(Format::Repetitive(8), &[2; 10]),
            Err(LenError::Short(17))
        );
        assert_eq!(item_len(Format::Repetitive(8), &[0]), Ok(1));
        // 3-octet elements chained by the FX of each element's last octet
        assert_eq!(
            item_len(Format::RepetitiveFxN(3), &[9, 9, 1, 9, 9, 0, 7]),
            Ok(6)
        );
        assert_eq!(
            item_len(Format::RepetitiveFxN(3), &[9, 9, 1, 9]),
            Err(LenError::Short(6))
        );
        assert_eq!(item_len(Format::Explicit, &[3, 0, 0, 0]), Ok(3));
        assert_eq!(
            item_len(Format::Explicit, &[0, 0]),
            Err(LenError::ZeroExplicit)
        );
        // compound: subfields 1 (2 octets) and 3 (extended), primary with one octet
        static SUBS: [Option<Format>; 3] = [Some(Format::Fixed(2)), None, Some(Format::Extended)];
        let data = [0b1010_0000, 9, 9, 1, 0];
        assert_eq!(item_len(Format::Compound(&SUBS), &data), Ok(5));
        // flags the unused subfield 2
        let bad = [0b0100_0000, 9, 9];
        assert_eq!(
            item_len(Format::Compound(&SUBS), &bad),
            Err(LenError::UndefinedSubfield(2))
        );
    }

    #[test]
    fn block_framing_errors() {
        let mut it = Blocks::new(&[48, 0]);
        assert!(matches!(
            it.next(),
            Some(Err(DecodeError::TruncatedBlockHeader {
                offset: 0,
                available: 2
            }))
        ));
        assert!(it.next().is_none());
        let mut it = Blocks::new(&[48, 0, 2]);
        assert!(matches!(
            it.next(),
            Some(Err(DecodeError::BlockLengthTooShort { len: 2, .. }))
        ));
        let mut it = Blocks::new(&[48, 0, 3, 48, 0, 9, 1]);
        assert!(matches!(it.next(), Some(Ok(Block { category: 48, .. }))));
        assert!(matches!(
            it.next(),
            Some(Err(DecodeError::BlockLengthExceedsData {
                offset: 3,
                len: 9,
                available: 4,
                ..
            }))
        ));
    }
}

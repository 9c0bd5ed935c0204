//! The tables a wasm module exports, checked (and repaired) after `wasm-opt`. Binaryen before
//! version 109 writes every exported table as table 0 (WebAssembly/binaryen#4711); Debian 12's
//! binaryen is 108. wasm-bindgen's glue exports its `externref` table, which is table 1 beside
//! the `funcref` table 0, so the page would fail at start ("Table.set(): Argument 1 is invalid
//! for table"). Each exported table is matched to the table of the element type it had before
//! `wasm-opt` and its index is rewritten in place.

use anyhow::{Context, Result, bail};

/// One table export: its name, the table index and where that index is encoded.
#[derive(Debug, PartialEq)]
struct TableExport {
    name: String,
    index: u32,
    /// Byte offset and length of the index's LEB128 encoding in the module.
    at: usize,
    len: usize,
}

/// The element type byte (`0x70` funcref, `0x6f` externref) of every table, imported ones
/// first, and the table exports.
#[derive(Debug, PartialEq)]
struct Tables {
    element_types: Vec<u8>,
    exports: Vec<TableExport>,
}

/// A reader over the module's bytes.
struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl Reader<'_> {
    fn byte(&mut self) -> Result<u8> {
        let b = *self
            .bytes
            .get(self.pos)
            .with_context(|| format!("the wasm ends early (at byte {})", self.pos))?;
        self.pos += 1;
        Ok(b)
    }

    fn u32(&mut self) -> Result<u32> {
        let mut value = 0u64;
        for shift in (0..35).step_by(7) {
            let b = self.byte()?;
            value |= u64::from(b & 0x7f) << shift;
            if b & 0x80 == 0 {
                return u32::try_from(value).context("a LEB128 value over u32");
            }
        }
        bail!("a LEB128 value longer than 5 bytes at byte {}", self.pos)
    }

    fn skip(&mut self, n: usize) -> Result<()> {
        if self.pos + n > self.bytes.len() {
            bail!("the wasm ends early (at byte {})", self.pos);
        }
        self.pos += n;
        Ok(())
    }

    fn name(&mut self) -> Result<String> {
        let len = self.u32()? as usize;
        let start = self.pos;
        self.skip(len)?;
        Ok(String::from_utf8_lossy(&self.bytes[start..self.pos]).into_owned())
    }

    /// Table or memory limits: a flags byte, the minimum and (flag bit 0) a maximum.
    fn limits(&mut self) -> Result<()> {
        let flags = self.byte()?;
        self.u32()?;
        if flags & 1 != 0 {
            self.u32()?;
        }
        Ok(())
    }
}

/// Read the module's tables and table exports.
fn tables(bytes: &[u8]) -> Result<Tables> {
    if bytes.get(..4) != Some(b"\0asm".as_slice()) {
        bail!("not a wasm module");
    }
    let mut r = Reader { bytes, pos: 8 };
    let mut t = Tables {
        element_types: Vec::new(),
        exports: Vec::new(),
    };
    while r.pos < bytes.len() {
        let id = r.byte()?;
        let size = r.u32()? as usize;
        let end = r.pos + size;
        match id {
            // Imports: module, name, kind and its description; kind 1 is a table.
            2 => {
                for _ in 0..r.u32()? {
                    r.name()?;
                    r.name()?;
                    match r.byte()? {
                        0 => {
                            r.u32()?;
                        }
                        1 => {
                            t.element_types.push(r.byte()?);
                            r.limits()?;
                        }
                        2 => r.limits()?,
                        3 => r.skip(2)?,
                        4 => {
                            r.byte()?;
                            r.u32()?;
                        }
                        kind => bail!("unknown import kind {kind}"),
                    }
                }
            }
            4 => {
                for _ in 0..r.u32()? {
                    t.element_types.push(r.byte()?);
                    r.limits()?;
                }
            }
            7 => {
                for _ in 0..r.u32()? {
                    let name = r.name()?;
                    let kind = r.byte()?;
                    let at = r.pos;
                    let index = r.u32()?;
                    if kind == 1 {
                        t.exports.push(TableExport {
                            name,
                            index,
                            at,
                            len: r.pos - at,
                        });
                    }
                }
            }
            _ => {}
        }
        r.pos = end;
    }
    Ok(t)
}

/// `value` as LEB128 in exactly `len` bytes (padded with continuation bytes, which wasm allows),
/// or `None` when it does not fit.
fn leb128_padded(value: u32, len: usize) -> Option<Vec<u8>> {
    if len == 0 || len > 5 || (len < 5 && u64::from(value) >= 1u64 << (7 * len)) {
        return None;
    }
    Some(
        (0..len)
            .map(|k| {
                let bits = ((value >> (7 * k)) & 0x7f) as u8;
                if k + 1 < len { bits | 0x80 } else { bits }
            })
            .collect(),
    )
}

/// Give every table `after` exports the element type it had in `before` (the module before
/// `wasm-opt`), rewriting misnumbered indices in place; returns how many were rewritten. Fails
/// when an export cannot be matched to exactly one table of its type.
pub fn repair_table_exports(before: &[u8], after: &mut [u8]) -> Result<usize> {
    let was = tables(before).context("reading the wasm before wasm-opt")?;
    let now = tables(after).context("reading the wasm after wasm-opt")?;
    let mut repaired = 0;
    for export in &now.exports {
        let Some(old) = was.exports.iter().find(|e| e.name == export.name) else {
            continue;
        };
        let wanted = *was
            .element_types
            .get(old.index as usize)
            .with_context(|| format!("table export '{}' names no table", old.name))?;
        if now.element_types.get(export.index as usize) == Some(&wanted) {
            continue;
        }
        let candidates: Vec<usize> = (0..now.element_types.len())
            .filter(|&k| now.element_types[k] == wanted)
            .collect();
        let [index] = candidates[..] else {
            bail!(
                "wasm-opt changed the table exported as '{}' and {} tables have its element type \
                 0x{wanted:02x}: cannot tell which it meant (binaryen 109 or newer does not do this)",
                export.name,
                candidates.len()
            );
        };
        let encoded = u32::try_from(index)
            .ok()
            .and_then(|i| leb128_padded(i, export.len))
            .with_context(|| format!("table index {index} does not fit in place"))?;
        after[export.at..export.at + export.len].copy_from_slice(&encoded);
        repaired += 1;
    }
    Ok(repaired)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A module with an imported funcref table, a defined funcref and externref table and an
    /// export of table `exported` named "externrefs".
    fn module(exported: u8) -> Vec<u8> {
        let mut m = b"\0asm\x01\0\0\0".to_vec();
        // Import "env" "t": a funcref table of at least 1.
        let import = [&[1u8, 3][..], b"env", &[1], b"t", &[1, 0x70, 0, 1]].concat();
        m.extend([2, import.len() as u8]);
        m.extend(import);
        // Tables: funcref (min 2, max 2) and externref (min 1).
        m.extend([4, 8, 2, 0x70, 1, 2, 2, 0x6f, 0, 1]);
        let export = [&[1u8, 10][..], b"externrefs", &[1, exported]].concat();
        m.extend([7, export.len() as u8]);
        m.extend(export);
        m
    }

    #[test]
    fn tables_and_their_exports_are_read() {
        let t = tables(&module(2)).unwrap();
        assert_eq!(t.element_types, vec![0x70, 0x70, 0x6f]);
        assert_eq!(t.exports.len(), 1);
        assert_eq!(
            (t.exports[0].name.as_str(), t.exports[0].index),
            ("externrefs", 2)
        );
    }

    #[test]
    fn a_misnumbered_table_export_is_repaired() {
        let before = module(2);
        let mut after = module(0);
        assert_eq!(repair_table_exports(&before, &mut after).unwrap(), 1);
        assert_eq!(after, before);
        // A correct module is left alone.
        let mut same = before.clone();
        assert_eq!(repair_table_exports(&before, &mut same).unwrap(), 0);
        assert_eq!(same, before);
    }

    #[test]
    fn an_ambiguous_export_is_refused() {
        // Exported funcref table 1 became 2 (externref): two funcref tables could be meant.
        let before = module(1);
        let mut after = module(2);
        assert!(repair_table_exports(&before, &mut after).is_err());
    }

    #[test]
    fn padded_leb128_keeps_its_length() {
        assert_eq!(leb128_padded(1, 1), Some(vec![1]));
        assert_eq!(leb128_padded(1, 2), Some(vec![0x81, 0]));
        assert_eq!(leb128_padded(200, 2), Some(vec![0xc8, 1]));
        assert_eq!(leb128_padded(200, 1), None);
        let mut r = Reader {
            bytes: &[0x81, 0x80, 0],
            pos: 0,
        };
        assert_eq!(r.u32().unwrap(), 1);
    }
}

//! A check on what wasm-opt returns: binaryen 108 (Debian's) renumbers the tables of a module
//! with a funcref and an externref table but keeps the export's old index, so wasm-bindgen's
//! `__wbindgen_externrefs` ends up naming the funcref table and the page fails at start
//! ("WebAssembly.Table.set(): Argument 1 is invalid for table"). The export's element type is
//! read from the table and export sections, before and after.

/// One unsigned LEB128 at `bytes[*at..]`, advancing `at`; `None` past the end.
fn leb(bytes: &[u8], at: &mut usize) -> Option<u64> {
    let mut value = 0u64;
    for shift in (0..64).step_by(7) {
        let b = *bytes.get(*at)?;
        *at += 1;
        value |= u64::from(b & 0x7f) << shift;
        if b < 0x80 {
            return Some(value);
        }
    }
    None
}

/// The element type byte (0x70 funcref, 0x6f externref) of the table exported as `name`;
/// `None` if the module has no such export or cannot be read. Imported tables are not
/// counted (wasm-bindgen output defines its tables).
pub fn exported_table_type(wasm: &[u8], name: &str) -> Option<u8> {
    let mut at = 8;
    let mut tables = Vec::new();
    let mut export = None;
    while at < wasm.len() {
        let id = *wasm.get(at)?;
        at += 1;
        let size = leb(wasm, &mut at)? as usize;
        let end = at.checked_add(size)?;
        let mut p = at;
        match id {
            4 => {
                for _ in 0..leb(wasm, &mut p)? {
                    tables.push(*wasm.get(p)?);
                    let flags = *wasm.get(p + 1)?;
                    p += 2;
                    leb(wasm, &mut p)?;
                    if flags & 1 != 0 {
                        leb(wasm, &mut p)?;
                    }
                }
            }
            7 => {
                for _ in 0..leb(wasm, &mut p)? {
                    let len = leb(wasm, &mut p)? as usize;
                    let export_name = wasm.get(p..p + len)?;
                    p += len;
                    let kind = *wasm.get(p)?;
                    p += 1;
                    let index = leb(wasm, &mut p)? as usize;
                    if kind == 1 && export_name == name.as_bytes() {
                        export = Some(index);
                    }
                }
            }
            _ => {}
        }
        at = end;
    }
    tables.get(export?).copied()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A module with a funcref and an externref table, exporting table `index` as "ext".
    fn module(index: u8) -> Vec<u8> {
        let mut m = b"\0asm\x01\0\0\0".to_vec();
        m.extend([4, 7, 2, 0x70, 0, 1, 0x6f, 0, 0]);
        m.extend([7, 7, 1, 3, b'e', b'x', b't', 1, index]);
        m
    }

    #[test]
    fn reads_the_exported_tables_element_type() {
        assert_eq!(exported_table_type(&module(1), "ext"), Some(0x6f));
        assert_eq!(exported_table_type(&module(0), "ext"), Some(0x70));
        assert_eq!(exported_table_type(&module(1), "other"), None);
        assert_eq!(exported_table_type(&module(5), "ext"), None);
        // A truncated module is unreadable, not a panic.
        assert_eq!(exported_table_type(&module(1)[..12], "ext"), None);
    }
}

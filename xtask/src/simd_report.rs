//! How much of the float arithmetic in the page's hot kernels is simd128, read from the built
//! wasm (its name section, before `wasm-opt` strips it): a scalar loop and a vectorised one
//! look the same in the sources and in the timings of a loaded machine, the instructions tell
//! them apart. `cargo xtask dist` prints one line per kernel; nothing fails on it.

use anyhow::{Context, Result};
use std::collections::HashMap;
use wasmparser::{KnownCustom, Name, Operator, Parser, Payload, TypeRef};

/// The kernels reported, each as a label and the prefix of its functions' demangled paths.
const HOT_KERNELS: [(&str, &str); 8] = [
    (
        "panel row kernel (assembly)",
        "panelnav::panel::row_kernel::",
    ),
    ("panel rows (assembly)", "panelnav::panel::assembly::"),
    ("GMRES product", "panelnav::panel::matvec::"),
    ("GMRES", "panelnav::panel::gmres::"),
    ("Schur drag", "panelnav::panel::schur::"),
    ("faer matrix-vector", "faer::linalg::matmul::matvec"),
    ("faer LU", "faer::linalg::lu::"),
    ("gemm kernels", "gemm"),
];

/// Float additions, subtractions, multiplications and divisions in one set of functions:
/// scalar ones and simd128 ones (each of which does two f64 or four f32 operations).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct FloatOps {
    /// Functions matched.
    pub(crate) functions: usize,
    /// `f64.add`, `f32.mul` and the like.
    pub(crate) scalar: usize,
    /// `f64x2.add`, `f32x4.mul`, relaxed multiply-adds and the like.
    pub(crate) simd: usize,
}

impl FloatOps {
    /// The share of the arithmetic instructions that are simd128 (0 without any).
    pub(crate) fn simd_share(&self) -> f64 {
        let all = self.scalar + self.simd;
        if all == 0 {
            0.0
        } else {
            self.simd as f64 / all as f64
        }
    }
}

/// Whether `op` is float arithmetic: `Some(true)` for simd128, `Some(false)` for scalar.
fn float_arithmetic(op: &Operator) -> Option<bool> {
    // The operators' names (`F64x2Mul`, `F64Add`) classify them without listing a hundred.
    let debug = format!("{op:?}");
    let name = debug.split([' ', '{', '(']).next().unwrap_or("");
    let arithmetic = ["Add", "Sub", "Mul", "Div", "Madd", "Nmadd"]
        .iter()
        .any(|a| name.ends_with(a));
    if !arithmetic {
        return None;
    }
    if name.starts_with("F64x2") || name.starts_with("F32x4") {
        Some(true)
    } else if name.starts_with("F64") || name.starts_with("F32") {
        Some(false)
    } else {
        None
    }
}

/// A legacy-mangled Rust symbol (`_ZN8panelnav5panel6matvec7product17h…E`) as its path
/// (`panelnav::panel::matvec::product`), without the hash; other names unchanged.
pub(crate) fn demangle(symbol: &str) -> String {
    let Some(mut rest) = symbol.strip_prefix("_ZN") else {
        return symbol.to_string();
    };
    let mut parts = Vec::new();
    while let Some(len_end) = rest.find(|c: char| !c.is_ascii_digit()) {
        let Ok(len) = rest[..len_end].parse::<usize>() else {
            break;
        };
        let Some(part) = rest.get(len_end..len_end + len) else {
            break;
        };
        let is_hash = part.len() == 17
            && part.starts_with('h')
            && part[1..].chars().all(|c| c.is_ascii_hexdigit());
        if !is_hash {
            parts.push(part);
        }
        rest = &rest[len_end + len..];
    }
    if parts.is_empty() {
        symbol.to_string()
    } else {
        parts.join("::")
    }
}

/// Scalar and simd128 float arithmetic per function of `wasm`, by demangled name; `Ok(None)`
/// when the module has no function names.
pub(crate) fn float_ops_by_function(wasm: &[u8]) -> Result<Option<HashMap<String, FloatOps>>> {
    let mut imported_functions = 0u32;
    let mut bodies = Vec::new();
    let mut names: HashMap<u32, String> = HashMap::new();
    for payload in Parser::new(0).parse_all(wasm) {
        match payload.context("reading the wasm")? {
            Payload::ImportSection(imports) => {
                for import in imports.into_imports() {
                    if matches!(import?.ty, TypeRef::Func(_) | TypeRef::FuncExact(_)) {
                        imported_functions += 1;
                    }
                }
            }
            Payload::CodeSectionEntry(body) => bodies.push(body),
            Payload::CustomSection(custom) => {
                if let KnownCustom::Name(reader) = custom.as_known() {
                    for name in reader {
                        if let Name::Function(map) = name? {
                            for naming in map {
                                let naming = naming?;
                                names.insert(naming.index, demangle(naming.name));
                            }
                        }
                    }
                }
            }
            _ => {}
        }
    }
    if names.is_empty() {
        return Ok(None);
    }
    let mut by_name: HashMap<String, FloatOps> = HashMap::new();
    for (k, body) in bodies.iter().enumerate() {
        let index = imported_functions + u32::try_from(k).context("over 2^32 functions")?;
        let Some(name) = names.get(&index) else {
            continue;
        };
        let ops = by_name.entry(name.clone()).or_default();
        ops.functions += 1;
        for op in body.get_operators_reader()? {
            match float_arithmetic(&op?) {
                Some(true) => ops.simd += 1,
                Some(false) => ops.scalar += 1,
                None => {}
            }
        }
    }
    Ok(Some(by_name))
}

/// One line per hot kernel: how many of the float arithmetic instructions in its code are
/// simd128 (counted in the code, not weighted by how often each runs).
pub(crate) fn simd_report(wasm: &[u8]) -> Result<Vec<String>> {
    let Some(by_name) = float_ops_by_function(wasm)? else {
        return Ok(vec![
            "the wasm has no function names: no simd128 report".into(),
        ]);
    };
    Ok(HOT_KERNELS
        .iter()
        .map(|(label, prefix)| {
            let mut sum = FloatOps::default();
            for (_, ops) in by_name.iter().filter(|(n, _)| n.starts_with(prefix)) {
                sum.functions += ops.functions;
                sum.scalar += ops.scalar;
                sum.simd += ops.simd;
            }
            format!(
                "{label}: {} of {} float arithmetic instructions are simd128 ({:.0} %; {} functions)",
                sum.simd,
                sum.simd + sum.scalar,
                100.0 * sum.simd_share(),
                sum.functions
            )
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `bytes` with its length in front (LEB128), as a wasm section or vector wants it.
    fn sized(bytes: &[u8]) -> Vec<u8> {
        let mut out = Vec::new();
        let mut n = bytes.len();
        loop {
            let b = (n & 0x7f) as u8;
            n >>= 7;
            if n == 0 {
                out.push(b);
                break;
            }
            out.push(b | 0x80);
        }
        out.extend_from_slice(bytes);
        out
    }

    /// A module of one `() -> ()` function named `name` whose body is `code` (no locals).
    fn module(name: &str, code: &[u8]) -> Vec<u8> {
        let mut m = b"\0asm\x01\0\0\0".to_vec();
        m.push(1); // types: one () -> ()
        m.extend(sized(&[1, 0x60, 0, 0]));
        m.push(3); // functions: one of type 0
        m.extend(sized(&[1, 0]));
        let mut body = vec![0]; // no locals
        body.extend_from_slice(code);
        body.push(0x0b); // end
        let mut code_section = vec![1];
        code_section.extend(sized(&body));
        m.push(10);
        m.extend(sized(&code_section));
        let mut names = sized(b"name");
        let mut function_names = vec![1, 0]; // one naming, function 0
        function_names.extend(sized(name.as_bytes()));
        names.push(1); // the function-names subsection
        names.extend(sized(&function_names));
        m.push(0);
        m.extend(sized(&names));
        m
    }

    #[test]
    fn scalar_and_simd_float_arithmetic_are_counted_apart() {
        let mut code = Vec::new();
        for _ in 0..2 {
            code.push(0x44); // f64.const 1.0
            code.extend_from_slice(&1.0f64.to_le_bytes());
        }
        code.extend_from_slice(&[0xa0, 0x1a]); // f64.add, drop
        for _ in 0..2 {
            code.extend_from_slice(&[0xfd, 0x0c]); // v128.const 0
            code.extend_from_slice(&[0; 16]);
        }
        code.extend_from_slice(&[0xfd, 0xf2, 0x01, 0x1a]); // f64x2.mul, drop
        for _ in 0..2 {
            code.extend_from_slice(&[0xfd, 0x0c]);
            code.extend_from_slice(&[0; 16]);
        }
        code.extend_from_slice(&[0xfd, 0xf0, 0x01, 0x1a]); // f64x2.add, drop
        let wasm = module(
            "_ZN8panelnav5panel6matvec7product17h0123456789abcdefE",
            &code,
        );
        let ops = float_ops_by_function(&wasm)
            .expect("a valid module")
            .expect("named functions");
        assert_eq!(
            ops.get("panelnav::panel::matvec::product"),
            Some(&FloatOps {
                functions: 1,
                scalar: 1,
                simd: 2
            })
        );
        let report = simd_report(&wasm).expect("a report");
        assert!(
            report.contains(
                &"GMRES product: 2 of 3 float arithmetic instructions are simd128 (67 %; 1 functions)"
                    .to_string()
            ),
            "{report:#?}"
        );
        assert!(
            report.contains(
                &"GMRES: 0 of 0 float arithmetic instructions are simd128 (0 %; 0 functions)"
                    .to_string()
            ),
            "{report:#?}"
        );
    }

    #[test]
    fn legacy_symbols_lose_their_hash_and_other_names_stay() {
        assert_eq!(
            demangle("_ZN4faer6linalg6matmul15matvec_rowmajor6matvec17hd0f83dcc30f058fdE"),
            "faer::linalg::matmul::matvec_rowmajor::matvec"
        );
        assert_eq!(demangle("memcpy"), "memcpy");
    }

    #[test]
    fn a_module_without_names_gets_no_report_rows() {
        let wasm = b"\0asm\x01\0\0\0".to_vec();
        assert_eq!(float_ops_by_function(&wasm).expect("valid"), None);
        assert_eq!(simd_report(&wasm).expect("valid").len(), 1);
    }
}

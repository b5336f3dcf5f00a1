//! NumPy `.npy` files (format 1.0), as `numpy.load` reads them.

/// `.npy` bytes for a C-order little-endian array: `dtype` is NumPy's type string (`<f4`, `<u4`,
/// `|u1`), `shape` its dimensions, `data` the raw element bytes.
pub fn encode(dtype: &str, shape: &[usize], data: &[u8]) -> Vec<u8> {
    let dims = shape.iter().map(|d| d.to_string()).collect::<Vec<_>>().join(", ");
    let mut header = format!(
        "{{'descr': '{dtype}', 'fortran_order': False, 'shape': ({dims}{}), }}",
        if shape.len() == 1 { "," } else { "" }
    );
    // Pad so that magic + lengths + header + newline is a multiple of 64.
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    out.extend_from_slice(data);
    out
}

/// `.npy` bytes of `f32` values with `shape`.
pub fn f32s(shape: &[usize], values: &[f32]) -> Vec<u8> {
    encode("<f4", shape, &values.iter().flat_map(|v| v.to_le_bytes()).collect::<Vec<u8>>())
}

/// `.npy` bytes of `u32` values with `shape`.
pub fn u32s(shape: &[usize], values: &[u32]) -> Vec<u8> {
    encode("<u4", shape, &values.iter().flat_map(|v| v.to_le_bytes()).collect::<Vec<u8>>())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_is_aligned_and_says_dtype_and_shape() {
        let b = u32s(&[2, 3], &[1, 2, 3, 4, 5, 6]);
        assert_eq!(&b[..8], b"\x93NUMPY\x01\x00");
        let hl = u16::from_le_bytes([b[8], b[9]]) as usize;
        assert_eq!((10 + hl) % 64, 0);
        let header = std::str::from_utf8(&b[10..10 + hl]).unwrap();
        assert!(header.starts_with("{'descr': '<u4', 'fortran_order': False, 'shape': (2, 3), }"));
        assert!(header.ends_with('\n'));
        assert_eq!(&b[10 + hl..10 + hl + 4], &1u32.to_le_bytes());
        assert_eq!(b.len(), 10 + hl + 24);
        assert!(std::str::from_utf8(&f32s(&[4], &[0.0; 4])[10..]).unwrap().contains("'shape': (4,)"));
    }
}

//! Decoding texture images: PNG and JPEG through `image`, KTX2 (KHR_texture_basisu) through
//! `ktx2` + `ruzstd` + `basis-universal` for UASTC and uncompressed RGBA8 payloads.
//!
//! ETC1S (BasisLZ) payloads cannot be transcoded in-process (the `basis-universal` crate has no
//! BasisLZ path): [`decode`] reports [`TextureError::NeedsConversion`], the loader falls back to the
//! material's base colour with a warning, and `modnav assets convert` rewrites such files with the
//! `basisu` tool.

use crate::model::Texture;

/// Why a texture image was not decoded.
#[derive(Debug, Clone, PartialEq)]
pub enum TextureError {
    /// The bytes are not a PNG, JPEG or KTX2 file we can decode.
    Invalid(String),
    /// A valid KTX2 whose payload must be converted offline (`modnav assets convert`).
    NeedsConversion(String),
}

impl std::fmt::Display for TextureError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TextureError::Invalid(s) => write!(f, "{s}"),
            TextureError::NeedsConversion(s) => {
                write!(f, "{s}; run `modnav assets convert` to transcode it with basisu")
            }
        }
    }
}

/// Whether `bytes` start with the KTX2 magic.
pub fn is_ktx2(bytes: &[u8]) -> bool {
    bytes.starts_with(&ktx2::MAGIC)
}

/// Decodes PNG, JPEG or KTX2 bytes into an RGBA8 texture.
pub fn decode(bytes: &[u8], name: &str) -> Result<Texture, TextureError> {
    if is_ktx2(bytes) {
        return decode_ktx2(bytes, name);
    }
    let img = image::load_from_memory(bytes).map_err(|e| TextureError::Invalid(format!("image decode failed: {e}")))?;
    let rgba = img.to_rgba8();
    Ok(Texture { name: name.to_string(), width: rgba.width(), height: rgba.height(), rgba8: rgba.into_raw() })
}

fn decode_ktx2(bytes: &[u8], name: &str) -> Result<Texture, TextureError> {
    let reader = ktx2::Reader::new(bytes).map_err(|e| TextureError::Invalid(format!("KTX2 parse failed: {e:?}")))?;
    let header = reader.header();
    let (w, h) = (header.pixel_width, header.pixel_height.max(1));
    if w == 0 || w > 16384 || h > 16384 {
        return Err(TextureError::Invalid(format!("KTX2 size {w}x{h} outside 1..16384")));
    }
    let level = reader.levels().next().ok_or_else(|| TextureError::Invalid("KTX2 has no mip level".into()))?;
    let payload: Vec<u8> = match header.supercompression_scheme {
        None => level.data.to_vec(),
        Some(ktx2::SupercompressionScheme::Zstandard) => {
            use std::io::Read;
            let mut out = Vec::new();
            let mut src = level.data;
            let mut dec = ruzstd::decoding::StreamingDecoder::new(&mut src)
                .map_err(|e| TextureError::Invalid(format!("KTX2 zstd: {e}")))?;
            dec.read_to_end(&mut out).map_err(|e| TextureError::Invalid(format!("KTX2 zstd: {e}")))?;
            out
        }
        Some(ktx2::SupercompressionScheme::BasisLZ) => {
            return Err(TextureError::NeedsConversion(format!("{name}: KTX2 ETC1S (BasisLZ) texture")))
        }
        Some(other) => return Err(TextureError::NeedsConversion(format!("{name}: KTX2 supercompression {other:?}"))),
    };
    let model = reader.basic_dfd().and_then(|d| d.color_model);
    match header.format {
        None if model == Some(ktx2::ColorModel::UASTC) => transcode_uastc(&payload, w, h, name),
        Some(ktx2::Format::R8G8B8A8_SRGB) | Some(ktx2::Format::R8G8B8A8_UNORM) => {
            let need = w as usize * h as usize * 4;
            if payload.len() < need {
                return Err(TextureError::Invalid(format!(
                    "KTX2 RGBA8 payload of {} bytes, need {need}",
                    payload.len()
                )));
            }
            Ok(Texture { name: name.into(), width: w, height: h, rgba8: payload[..need].to_vec() })
        }
        f => Err(TextureError::NeedsConversion(format!("{name}: KTX2 format {f:?} / colour model {model:?}"))),
    }
}

fn transcode_uastc(payload: &[u8], w: u32, h: u32, name: &str) -> Result<Texture, TextureError> {
    let (bx, by) = (w.div_ceil(4), h.div_ceil(4));
    let need_in = (bx * by * 16) as usize;
    if payload.len() < need_in {
        return Err(TextureError::Invalid(format!("{name}: UASTC payload of {} bytes, need {need_in}", payload.len())));
    }
    // The safe wrapper of basis-universal 0.3 sizes its RGBA32 output buffer by blocks, not pixels,
    // and overruns it; call the transcoder directly with a buffer of w·h·4 bytes.
    basis_universal::transcoder_init();
    let mut out = vec![0u8; (w * h * 4) as usize];
    // SAFETY: `out` holds w·h RGBA32 pixels with a row pitch of w; the transcoder writes at most
    // `min(4, w − 4·bx)` × `min(4, h − 4·by)` pixels per block and reads `need_in` input bytes.
    let ok = unsafe {
        let t = basis_universal_sys::low_level_uastc_transcoder_new();
        let ok = basis_universal_sys::low_level_uastc_transcoder_transcode_slice(
            t,
            out.as_mut_ptr().cast(),
            bx,
            by,
            payload.as_ptr(),
            need_in as u32,
            basis_universal_sys::basist_block_format_cRGBA32,
            4,
            false,
            true,
            w,
            h,
            w,
            std::ptr::null_mut(),
            h,
            -1,
            -1,
            0,
        );
        basis_universal_sys::low_level_uastc_transcoder_delete(t);
        ok
    };
    if !ok {
        return Err(TextureError::Invalid(format!("{name}: UASTC transcode failed")));
    }
    Ok(Texture { name: name.into(), width: w, height: h, rgba8: out })
}

//! Screenshots of the window: the surface texture read back through the renderer's readback
//! helpers (the offscreen images' own), swizzled to RGBA and written as a PNG.

use crate::ScreenshotError;
use proxemic_render::offscreen::read_rows;
use proxemic_render::{Image, ReadbackError};
use std::path::Path;

/// Writes `image` to `path`, making its folder.
pub(super) fn save(image: &Image, path: &Path) -> Result<(), ScreenshotError> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)?;
    }
    Ok(image.save_png(path)?)
}

/// Maps the copied surface texture and unpads its rows into RGBA (BGRA surfaces swizzled).
pub(crate) fn read_back(
    device: &wgpu::Device,
    buffer: &wgpu::Buffer,
    size_px: [u32; 2],
    format: wgpu::TextureFormat,
) -> Result<Image, ReadbackError> {
    let mut rgba = read_rows(device, buffer, size_px)?;
    let bgra = matches!(
        format,
        wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Bgra8UnormSrgb
    );
    for px in rgba.chunks_exact_mut(4) {
        if bgra {
            px.swap(0, 2);
        }
        // The window is opaque: alpha from a compositor-less surface is meaningless.
        px[3] = 255;
    }
    Ok(Image { size_px, rgba })
}

//! Offscreen rendering: a texture to draw into on the shared [`Gpu`], readback with rows
//! padded to 256 bytes (which the viewer's screenshots use too), and PNG encoding.

use super::gpu::Renderer;
use super::{Gpu, ReadbackError, RenderError};
use proxemic_frame::{Camera, Frame};
use std::path::Path;

/// The texture format of offscreen images: 8-bit RGBA whose values are the sRGB-encoded
/// colours of the frame, so blending happens in sRGB space as in most 2D drawing tools and
/// the bytes read back go straight into a PNG.
pub const OFFSCREEN_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// An RGBA8 image, rows top to bottom, no padding.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Image {
    /// `[width, height]`, pixels.
    pub size_px: [u32; 2],
    /// `width * height * 4` bytes, sRGB-encoded, straight alpha.
    pub rgba: Vec<u8>,
}

impl Image {
    /// The pixel at column `x`, row `y` (from the top).
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 4] {
        let i = ((y * self.size_px[0] + x) * 4) as usize;
        [
            self.rgba[i],
            self.rgba[i + 1],
            self.rgba[i + 2],
            self.rgba[i + 3],
        ]
    }

    /// `self` and `right` side by side, as one image (two panels of one animation frame).
    ///
    /// # Panics
    /// If their heights differ: panels are rendered to one height.
    pub fn beside(&self, right: &Image) -> Image {
        let [lw, h] = self.size_px;
        let [rw, rh] = right.size_px;
        assert_eq!(h, rh, "panels side by side have one height");
        let (l_row, r_row) = (lw as usize * 4, rw as usize * 4);
        let mut rgba = Vec::with_capacity(self.rgba.len() + right.rgba.len());
        for (l, r) in self
            .rgba
            .chunks_exact(l_row)
            .zip(right.rgba.chunks_exact(r_row))
        {
            rgba.extend_from_slice(l);
            rgba.extend_from_slice(r);
        }
        Image {
            size_px: [lw + rw, h],
            rgba,
        }
    }

    /// `self` with `below` under it, as one image (a strip of plots under the arena).
    ///
    /// # Panics
    /// If their widths differ.
    pub fn above(&self, below: &Image) -> Image {
        assert_eq!(
            self.size_px[0], below.size_px[0],
            "images stacked have one width"
        );
        let mut rgba = self.rgba.clone();
        rgba.extend_from_slice(&below.rgba);
        Image {
            size_px: [self.size_px[0], self.size_px[1] + below.size_px[1]],
            rgba,
        }
    }

    /// Encodes the image as a PNG.
    pub fn encode_png(&self) -> Result<Vec<u8>, RenderError> {
        let mut bytes = Vec::new();
        {
            let mut encoder = png::Encoder::new(&mut bytes, self.size_px[0], self.size_px[1]);
            encoder.set_color(png::ColorType::Rgba);
            encoder.set_depth(png::BitDepth::Eight);
            // Fast compression: frames are written every few ticks during a run.
            encoder.set_compression(png::Compression::Fast);
            let mut writer = encoder.write_header().map_err(RenderError::PngEncode)?;
            writer
                .write_image_data(&self.rgba)
                .map_err(RenderError::PngEncode)?;
        }
        Ok(bytes)
    }

    /// Writes the image as a PNG file.
    pub fn save_png(&self, path: &Path) -> Result<(), RenderError> {
        let bytes = self.encode_png()?;
        std::fs::write(path, bytes).map_err(|source| RenderError::Io {
            path: path.to_path_buf(),
            source,
        })
    }

    /// Reads an 8-bit RGBA PNG (as written by [`Image::save_png`]).
    pub fn load_png(path: &Path) -> Result<Image, RenderError> {
        let file = std::fs::File::open(path).map_err(|source| RenderError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let decoder = png::Decoder::new(std::io::BufReader::new(file));
        let mut reader = decoder
            .read_info()
            .map_err(|source| RenderError::PngDecode {
                path: path.to_path_buf(),
                source,
            })?;
        let info = reader.info();
        if info.color_type != png::ColorType::Rgba || info.bit_depth != png::BitDepth::Eight {
            return Err(RenderError::PngFormat {
                path: path.to_path_buf(),
                color_type: info.color_type,
                bit_depth: info.bit_depth,
            });
        }
        let size_px = [info.width, info.height];
        let mut rgba = vec![0; reader.output_buffer_size().unwrap_or(0)];
        reader
            .next_frame(&mut rgba)
            .map_err(|source| RenderError::PngDecode {
                path: path.to_path_buf(),
                source,
            })?;
        rgba.truncate((size_px[0] * size_px[1] * 4) as usize);
        Ok(Image { size_px, rgba })
    }
}

/// A 2D texture of `size_px` in `format` that can be drawn into and copied out of (an
/// offscreen image, a window's cached panels), with its view.
pub fn render_target(
    device: &wgpu::Device,
    label: &str,
    format: wgpu::TextureFormat,
    size_px: [u32; 2],
) -> (wgpu::Texture, wgpu::TextureView) {
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width: size_px[0],
            height: size_px[1],
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    });
    let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
    (texture, view)
}

/// Bytes per row of a copy from a texture `width_px` wide, padded to
/// `COPY_BYTES_PER_ROW_ALIGNMENT` (256) as texture-to-buffer copies require.
pub fn padded_row_bytes(width_px: u32) -> u32 {
    let unpadded = width_px * 4;
    let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    unpadded.div_ceil(align) * align
}

/// A buffer that [`copy_to_readback`] fills from a texture of `size_px`, rows padded.
pub fn readback_buffer(device: &wgpu::Device, label: &str, size_px: [u32; 2]) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: padded_row_bytes(size_px[0]) as u64 * size_px[1] as u64,
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    })
}

/// Encodes the copy of all of `texture` (`size_px`, 4 bytes a pixel) into `buffer`, made by
/// [`readback_buffer`].
pub fn copy_to_readback(
    encoder: &mut wgpu::CommandEncoder,
    texture: &wgpu::Texture,
    buffer: &wgpu::Buffer,
    size_px: [u32; 2],
) {
    encoder.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo {
            texture,
            mip_level: 0,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        wgpu::TexelCopyBufferInfo {
            buffer,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(padded_row_bytes(size_px[0])),
                rows_per_image: Some(size_px[1]),
            },
        },
        wgpu::Extent3d {
            width: size_px[0],
            height: size_px[1],
            depth_or_array_layers: 1,
        },
    );
}

/// Waits for the GPU, maps `buffer` (filled by [`copy_to_readback`] from a texture of
/// `size_px`) and returns its rows without their padding, top to bottom, 4 bytes a pixel in
/// the texture's own channel order.
pub fn read_rows(
    device: &wgpu::Device,
    buffer: &wgpu::Buffer,
    size_px: [u32; 2],
) -> Result<Vec<u8>, ReadbackError> {
    let (tx, rx) = std::sync::mpsc::channel();
    buffer.map_async(wgpu::MapMode::Read, .., move |r| {
        // The receiver waits below; a send can only fail if it is gone.
        let _ = tx.send(r);
    });
    device.poll(wgpu::PollType::wait_indefinitely())?;
    rx.recv()??;
    let row_bytes = padded_row_bytes(size_px[0]) as usize;
    let tight = size_px[0] as usize * 4;
    let mut rgba = Vec::with_capacity(tight * size_px[1] as usize);
    {
        let mapped = buffer.get_mapped_range(..)?;
        for row in mapped.chunks_exact(row_bytes) {
            rgba.extend_from_slice(&row[..tight]);
        }
    }
    buffer.unmap();
    Ok(rgba)
}

/// A renderer with its own texture and readback buffer, for PNG frames and tests.
pub struct Offscreen {
    gpu: Gpu,
    renderer: Renderer,
    size_px: [u32; 2],
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    readback: wgpu::Buffer,
}

impl Offscreen {
    /// Opens a GPU (see [`Gpu::new`]) and allocates an image of `size_px`.
    pub fn new(size_px: [u32; 2]) -> Result<Offscreen, RenderError> {
        Ok(Offscreen::with_gpu(Gpu::new()?, size_px))
    }

    /// Allocates an image of `size_px` in [`OFFSCREEN_FORMAT`] on an open GPU.
    pub fn with_gpu(gpu: Gpu, size_px: [u32; 2]) -> Offscreen {
        Offscreen::with_format(gpu, size_px, OFFSCREEN_FORMAT)
    }

    /// Allocates an image of `size_px` in `format`, one of `Rgba8Unorm` and `Rgba8UnormSrgb`
    /// (the readback assumes 4 bytes per pixel in RGBA order). With the sRGB format the GPU
    /// encodes on write, as it does for a window's sRGB surface.
    pub fn with_format(gpu: Gpu, size_px: [u32; 2], format: wgpu::TextureFormat) -> Offscreen {
        assert!(
            matches!(
                format,
                wgpu::TextureFormat::Rgba8Unorm | wgpu::TextureFormat::Rgba8UnormSrgb
            ),
            "offscreen images are RGBA8, got {format:?}"
        );
        let size_px = [size_px[0].max(1), size_px[1].max(1)];
        let renderer = Renderer::new(&gpu.device, format);
        let (texture, view) = render_target(&gpu.device, "proxemic offscreen", format, size_px);
        let readback = readback_buffer(&gpu.device, "proxemic readback", size_px);
        Offscreen {
            gpu,
            renderer,
            size_px,
            texture,
            view,
            readback,
        }
    }

    /// The GPU this draws on.
    pub fn gpu(&self) -> &Gpu {
        &self.gpu
    }

    /// The image size, pixels.
    pub fn size_px(&self) -> [u32; 2] {
        self.size_px
    }

    /// Draws `frame` through `camera` and reads the image back (waits for the GPU).
    pub fn render(&mut self, frame: &Frame, camera: &Camera) -> Result<Image, RenderError> {
        let Gpu { device, queue, .. } = &self.gpu;
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("proxemic offscreen"),
        });
        self.renderer.encode(
            device,
            queue,
            &mut encoder,
            &self.view,
            self.size_px,
            frame,
            camera,
        );
        copy_to_readback(&mut encoder, &self.texture, &self.readback, self.size_px);
        queue.submit(Some(encoder.finish()));
        let rgba = read_rows(device, &self.readback, self.size_px)?;
        Ok(Image {
            size_px: self.size_px,
            rgba,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_are_padded_to_256_bytes() {
        assert_eq!(padded_row_bytes(64), 256);
        assert_eq!(padded_row_bytes(65), 512);
        assert_eq!(padded_row_bytes(320), 1280);
        assert_eq!(padded_row_bytes(1), 256);
    }

    #[test]
    fn png_round_trips() {
        let image = Image {
            size_px: [3, 2],
            rgba: (0..24).map(|i| (i * 10) as u8).collect(),
        };
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("x.png");
        image.save_png(&path).unwrap();
        assert_eq!(Image::load_png(&path).unwrap(), image);
        assert_eq!(image.pixel(1, 1), [160, 170, 180, 190]);
    }

    #[test]
    fn images_join_side_by_side_and_stacked() {
        let solid = |size_px: [u32; 2], v: u8| Image {
            size_px,
            rgba: vec![v; (size_px[0] * size_px[1] * 4) as usize],
        };
        let (a, b) = (solid([2, 3], 10), solid([5, 3], 200));
        let ab = a.beside(&b);
        assert_eq!(ab.size_px, [7, 3]);
        for y in 0..3 {
            assert_eq!(ab.pixel(1, y), [10; 4]);
            assert_eq!(ab.pixel(2, y), [200; 4]);
            assert_eq!(ab.pixel(6, y), [200; 4]);
        }
        let stacked = ab.above(&solid([7, 2], 99));
        assert_eq!(stacked.size_px, [7, 5]);
        assert_eq!(stacked.pixel(0, 2), [10; 4]);
        assert_eq!(stacked.pixel(0, 3), [99; 4]);
        assert_eq!(stacked.pixel(6, 4), [99; 4]);
    }
}

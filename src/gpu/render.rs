//! Buffers, pipelines and the tiled dispatch: each tile is its own
//! submission, small enough that no dispatch trips a driver watchdog.

use std::time::Instant;

use super::device::{Gpu, select_adapter};
use super::encode::{Encoded, encode_with};
use super::error::GpuError;
use super::layout::{self, GpuParams, GpuPixel};
use super::setup::{Buffers, Pipelines, Plan};
use super::shader::Variant;
use crate::Error;
use crate::image::Image;
use crate::render::{PixelData, RayCounts, Render};
use crate::scene::Scene;

/// Samples (invocations) one dispatch may run: bounds its time and the
/// sample buffer (16 bytes each).
pub const MAX_SAMPLES_PER_DISPATCH: u32 = 1 << 18;

/// Default tile side in pixels (shrunk when supersampling needs it).
pub const DEFAULT_TILE: u32 = 256;

/// How to run the GPU tracer.
#[derive(Clone, Copy, Default)]
pub struct GpuOptions<'a> {
    /// Adapter index or part of its name; `None` picks the best.
    pub adapter: Option<&'a str>,
    /// Tile side in pixels; 0 means [`DEFAULT_TILE`].
    pub tile: u32,
    /// Shader variant; `None` specialises it for the scene (and unrolls a
    /// small scene's object lists, see `lists`).
    pub variant: Option<Variant>,
    /// Keep the loops over the storage buffers even where the scene's lists
    /// could be unrolled (the benchmark's comparison).
    pub loops: bool,
    /// Called with the number of pixels finished since the last call (a
    /// tile at a time).
    pub progress: Option<&'a (dyn Fn(u64) + Sync)>,
    /// Also keep the per-pixel extras (unclamped colour, rays, depth).
    pub pixel_data: bool,
    /// The loops (or unrolled lists) or the BVH.
    pub accel: crate::accel::Accel,
    /// Called during the BVH build with (primitives placed, total).
    pub build_progress: Option<&'a (dyn Fn(usize, usize) + Sync)>,
}

/// A scene uploaded with its pipelines, ready to render (and re-render).
pub struct GpuRenderer {
    pub(super) gpu: Gpu,
    encoded: Encoded,
    pub(super) pipelines: Pipelines,
    pub(super) buffers: Buffers,
    /// The camera's eye: the GPU's positions are relative to it.
    pub(super) eye: glam::DVec3,
    tile: u32,
    /// Seconds spent choosing the adapter, compiling and uploading.
    pub setup_seconds: f64,
}

/// Workgroups of `trace_samples` for a tile: one per block and sample.
pub(super) fn trace_groups(tw: u32, th: u32, samples: u32) -> u32 {
    tw.div_ceil(layout::BLOCK) * th.div_ceil(layout::BLOCK) * samples * samples
}

impl GpuRenderer {
    /// Picks the adapter, checks its limits against the scene (`Plan`),
    /// compiles the scene's shader variant (`Pipelines`) and uploads the
    /// scene (`Buffers`).
    pub fn new(scene: &Scene, options: &GpuOptions) -> Result<Self, Error> {
        Self::build(scene, options, 0)
    }

    /// As [`GpuRenderer::new`], with the device holding the two extra
    /// storage bindings that [`GpuRenderer::probe`] needs.
    pub fn for_probes(scene: &Scene, options: &GpuOptions) -> Result<Self, Error> {
        Self::build(scene, options, super::probe::PROBE_BINDINGS)
    }

    fn build(scene: &Scene, options: &GpuOptions, extra_bindings: u32) -> Result<Self, Error> {
        let start = Instant::now();
        let encoded = encode_with(
            scene,
            options.accel,
            options.build_progress.unwrap_or(&|_, _| {}),
        );
        let mut plan = Plan::new(scene, &encoded, options);
        plan.needs.storage_buffers += extra_bindings;
        let gpu = Gpu::open(select_adapter(options.adapter)?, &plan.needs)?;
        let mut variant = options.variant.unwrap_or_else(|| Variant::for_scene(scene));
        variant.bvh = encoded.bvh;
        let pipelines = Pipelines::compile(&gpu, &variant, plan.lists.as_ref())?;
        let buffers = Buffers::upload(&gpu, &encoded, &plan, &pipelines.bind_group_layout);
        gpu.take_error()?;
        let mut renderer = Self {
            gpu,
            encoded,
            pipelines,
            buffers,
            eye: scene.camera.eye,
            tile: plan.tile,
            setup_seconds: 0.0,
        };
        // Drivers such as lavapipe compile the pipeline on its first
        // dispatch: one pixel traced here makes that part of the set-up,
        // not of the first render's time.
        renderer.trace_tile(0, 0, 1, 1)?;
        renderer.setup_seconds = start.elapsed().as_secs_f64();
        Ok(renderer)
    }

    /// Bytes of the BVH and mesh buffers (nodes, primitives, vertices,
    /// normals) on the device.
    pub fn bvh_bytes(&self) -> u64 {
        let e = &self.encoded;
        (e.nodes.len() * size_of::<layout::GpuNode>()
            + e.prims.len() * size_of::<layout::GpuPrim>()
            + (e.vertices.len() + e.normals.len()) * 16) as u64
    }

    /// The adapter's name.
    pub fn adapter_name(&self) -> String {
        self.gpu.adapter.get_info().name
    }

    /// The tile side actually used.
    pub fn tile(&self) -> u32 {
        self.tile
    }

    fn wait(&self) -> Result<(), Error> {
        self.gpu
            .device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| GpuError::Readback(format!("waiting for the GPU: {e}")))?;
        self.gpu.take_error()
    }

    /// Maps `buffer`, copies its first `len` bytes out and unmaps it.
    pub(super) fn read(&self, buffer: &wgpu::Buffer, len: u64) -> Result<Vec<u8>, Error> {
        let (tx, rx) = std::sync::mpsc::channel();
        buffer.map_async(wgpu::MapMode::Read, ..len, move |r| {
            let _ = tx.send(r);
        });
        self.wait()?;
        rx.recv()
            .map_err(|_| GpuError::Readback("the GPU never answered".into()))?
            .map_err(|e| GpuError::Readback(e.to_string()))?;
        let bytes = buffer
            .get_mapped_range(..len)
            .map_err(|e| GpuError::Readback(e.to_string()))?
            .to_vec();
        buffer.unmap();
        Ok(bytes)
    }

    /// Traces and resolves one tile and reads its packed pixels back.
    fn trace_tile(&self, tx: u32, ty: u32, tw: u32, th: u32) -> Result<Vec<u8>, Error> {
        let p = self.encoded.params;
        let queue = &self.gpu.queue;
        let params = GpuParams {
            tile_x: tx,
            tile_y: ty,
            tile_w: tw,
            tile_h: th,
            ..p
        };
        queue.write_buffer(&self.buffers.params, 0, bytemuck::bytes_of(&params));
        let mut encoder = self
            .gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("tile"),
            });
        {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("trace tile"),
                timestamp_writes: None,
            });
            pass.set_bind_group(0, &self.buffers.bind_group, &[]);
            pass.set_pipeline(&self.pipelines.trace);
            pass.dispatch_workgroups(trace_groups(tw, th, p.samples), 1, 1);
            pass.set_pipeline(&self.pipelines.resolve);
            pass.dispatch_workgroups((tw * th).div_ceil(layout::WORKGROUP_SIZE), 1, 1);
        }
        let bytes = u64::from(tw * th) * size_of::<GpuPixel>() as u64;
        encoder.copy_buffer_to_buffer(&self.buffers.pixels, 0, &self.buffers.readback, 0, bytes);
        queue.submit([encoder.finish()]);
        self.read(&self.buffers.readback, bytes)
    }

    /// Renders the whole image, tile by tile; `pixel_data` keeps the
    /// per-pixel extras too.
    pub fn render_with(
        &self,
        progress: Option<&(dyn Fn(u64) + Sync)>,
        pixel_data: bool,
    ) -> Result<Render, Error> {
        let start = Instant::now();
        let p = self.encoded.params;
        let (w, h) = (p.width, p.height);
        let mut rgb8 = crate::image::blank_rgb8(w, h)?;
        let mut data = pixel_data.then(|| PixelData::with_len(rgb8.len() / 3));
        let queue = &self.gpu.queue;
        let device = &self.gpu.device;
        let mut clear = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("clear counters"),
        });
        clear.clear_buffer(&self.buffers.counters, 0, None);
        queue.submit([clear.finish()]);

        for ty in (0..h).step_by(self.tile as usize) {
            let th = self.tile.min(h - ty);
            for tx in (0..w).step_by(self.tile as usize) {
                let tw = self.tile.min(w - tx);
                let raw = self.trace_tile(tx, ty, tw, th)?;
                let tile_pixels: &[GpuPixel] = bytemuck::cast_slice(&raw);
                // The tile's rows are packed (tw pixels each): place them in the image.
                for row in 0..th as usize {
                    for col in 0..tw as usize {
                        let px = &tile_pixels[row * tw as usize + col];
                        let at = (ty as usize + row) * w as usize + tx as usize + col;
                        rgb8[at * 3..at * 3 + 3].copy_from_slice(&px.rgba.to_le_bytes()[..3]);
                        if let Some(d) = data.as_mut() {
                            d.hdr[at] = px.hdr;
                            d.rays[at] = px.rays;
                            d.deepest[at] = u8::try_from(px.deepest).unwrap_or(u8::MAX);
                        }
                    }
                }
                if let Some(f) = progress {
                    f(u64::from(tw * th));
                }
            }
        }

        let counter_bytes = u64::from(layout::COUNTER_SLOTS) * 4;
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("read counters"),
        });
        encoder.copy_buffer_to_buffer(
            &self.buffers.counters,
            0,
            &self.buffers.counter_readback,
            0,
            counter_bytes,
        );
        queue.submit([encoder.finish()]);
        let raw = self.read(&self.buffers.counter_readback, counter_bytes)?;
        let word = |slot: u32| -> u64 {
            let i = slot as usize * 4;
            u64::from(u32::from_le_bytes(
                raw[i..i + 4].try_into().expect("4 bytes"),
            ))
        };
        let pair = |slot: u32| word(slot) | word(slot + 1) << 32;
        Ok(Render {
            image: Image::from_rgb8(w, h, rgb8),
            rays: RayCounts {
                primary: pair(layout::COUNTER_PRIMARY),
                secondary: pair(layout::COUNTER_SECONDARY),
                shadow: pair(layout::COUNTER_SHADOW),
                deepest: data
                    .as_ref()
                    .map_or(0, |d| d.deepest.iter().copied().max().unwrap_or(0).into()),
            },
            seconds: start.elapsed().as_secs_f64(),
            setup_seconds: self.setup_seconds,
            pixels: data,
        })
    }

    /// Renders the whole image, tile by tile.
    pub fn render(&self, progress: Option<&(dyn Fn(u64) + Sync)>) -> Result<Render, Error> {
        self.render_with(progress, false)
    }
}

/// Renders `scene` on the GPU: setup, then the tiled render.
pub fn render(scene: &Scene, options: &GpuOptions) -> Result<Render, Error> {
    let renderer = GpuRenderer::new(scene, options)?;
    renderer.render_with(options.progress, options.pixel_data)
}

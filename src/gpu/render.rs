//! Buffers, pipelines and the tiled dispatch: each tile is its own
//! submission, small enough that no dispatch trips a driver watchdog, and
//! [`IN_FLIGHT`] of them are submitted ahead of the one being read back.

use std::time::Instant;

use super::device::{Gpu, select_adapter};
use super::encode::{Encoded, encode_with};
use super::error::GpuError;
use super::layout::{self, GpuParams, GpuPixel};
use super::setup::{Buffers, IN_FLIGHT, Pipelines, Plan};
use super::shader::Variant;
use crate::Error;
use crate::image::Image;
use crate::render::{PixelData, RayCounts, Render};
use crate::scene::Scene;

/// Samples (invocations) one dispatch may run on a software adapter (the
/// CPU runs it): bounds its time and the sample buffer (32 bytes each).
pub const MAX_SAMPLES_PER_DISPATCH: u32 = 1 << 18;

/// Default tile side in pixels on a software adapter such as lavapipe
/// (shrunk when supersampling needs it): measured there, larger tiles gain
/// nothing and make the progress bar coarse.
pub const DEFAULT_TILE: u32 = 256;

/// A hardware GPU (discrete, integrated or virtual) wants large
/// dispatches to fill its thousands of lanes: its default tile side and
/// per-dispatch sample budget (16 384 workgroups of 64, 32 MiB of samples;
/// at most `max_compute_workgroups_per_dimension` groups either way).
pub const HARDWARE_TILE: u32 = 1024;
pub const HARDWARE_MAX_SAMPLES_PER_DISPATCH: u32 = 1 << 20;

/// The default tile side and sample budget for an adapter of `device_type`.
pub fn tile_defaults(device_type: wgpu::DeviceType) -> (u32, u32) {
    match device_type {
        wgpu::DeviceType::Cpu | wgpu::DeviceType::Other => (DEFAULT_TILE, MAX_SAMPLES_PER_DISPATCH),
        _ => (HARDWARE_TILE, HARDWARE_MAX_SAMPLES_PER_DISPATCH),
    }
}

/// How to run the GPU tracer.
#[derive(Clone, Copy, Default)]
pub struct GpuOptions<'a> {
    /// Adapter index or part of its name; `None` picks the best.
    pub adapter: Option<&'a str>,
    /// Tile side in pixels; 0 picks it by the adapter's type
    /// ([`tile_defaults`]).
    pub tile: u32,
    /// Shader variant; `None` specialises it for the scene (and unrolls a
    /// small scene's object lists, see `lists`).
    pub variant: Option<Variant>,
    /// Keep the loops over the storage buffers even where the scene's lists
    /// could be unrolled (the benchmark's comparison).
    pub loops: bool,
    /// Called with the number of pixels finished since the last call (a
    /// tile at a time).
    pub progress: Option<crate::render::Progress<'a>>,
    /// Also keep the per-pixel extras (unclamped colour, rays, depth).
    pub pixel_data: bool,
    /// The loops (or unrolled lists) or the BVH.
    pub accel: crate::accel::Accel,
    /// Called during the BVH build with (primitives placed, total).
    pub build_progress: Option<&'a (dyn Fn(usize, usize) + Sync)>,
    /// Called during the photon pass with the photons shot since the last
    /// call.
    pub photon_progress: Option<&'a (dyn Fn(u64) + Sync)>,
    /// Trace only this part of the image (the render's image is the
    /// region's size); `None` is the whole image.
    pub region: Option<crate::render::Region>,
}

/// A scene uploaded with its pipelines, ready to render (and re-render).
pub struct GpuRenderer {
    pub(super) gpu: std::sync::Arc<Gpu>,
    pub(super) encoded: Encoded,
    pub(super) pipelines: std::sync::Arc<Pipelines>,
    pub(super) buffers: Buffers,
    /// The camera's eye: the GPU's positions are relative to it.
    pub(super) eye: glam::DVec3,
    tile: u32,
    /// The scene's adaptive antialiasing, if it asks for it.
    adaptive: Option<crate::scene::Adaptive>,
    /// How the scene was encoded (lists or BVH), for `set_frame`.
    accel: crate::accel::Accel,
    /// Seconds spent choosing the adapter, compiling and uploading.
    pub setup_seconds: f64,
    /// The buffers' plan, for uploading them again with a photon map.
    plan: Plan,
    /// The photon map the trace kernel gathers from (`shadows =
    /// "caustics"`), as shot for the current frame.
    pub photon_map: Option<crate::photon::PhotonMap>,
}

/// The structure a render on `adapter` takes for `requested`: ray queries
/// only where asked for or, for `auto`, on a hardware adapter that offers
/// them and a scene with a mesh (on lavapipe the compute BVH measured
/// faster: BENCHMARKS.md, "Ray queries and the compute walk"); `rayquery` on an adapter without
/// them is refused.
pub(super) fn resolve_accel(
    requested: crate::accel::Accel,
    adapter: &wgpu::Adapter,
    scene: &Scene,
) -> Result<crate::accel::Accel, Error> {
    use crate::accel::Accel;
    let offered = super::ray_query::offered(adapter);
    match requested {
        Accel::RayQuery if !offered => Err(GpuError::NoRayQuery {
            adapter: adapter.get_info().name,
        }
        .into()),
        Accel::Auto
            if offered
                && adapter.get_info().device_type != wgpu::DeviceType::Cpu
                && scene.has_mesh() =>
        {
            Ok(Accel::RayQuery)
        }
        a => Ok(a),
    }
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
        let adapter = select_adapter(options.adapter)?;
        let accel = resolve_accel(options.accel, &adapter, scene)?;
        let encoded = encode_with(scene, accel, options.build_progress.unwrap_or(&|_, _| {}));
        let mut plan = Plan::new(scene, &encoded, options, adapter.get_info().device_type);
        plan.needs.storage_buffers += extra_bindings;
        let mut variant = options.variant.unwrap_or_else(|| Variant::for_scene(scene));
        variant.bvh = encoded.bvh;
        variant.ray_query = encoded.ray_query;
        let photon_plan = crate::photon::plan(scene).filter(|_| {
            variant.caustics && scene.render.shadows == crate::scene::ShadowMode::Caustics
        });
        if let Some(p) = &photon_plan {
            plan.needs.storage_buffers += super::photon::PHOTON_BINDINGS;
            // Refused up front: a map of one photon kept per photon shot
            // must fit one storage binding.
            let bytes = p.per_pass * u64::from(p.passes()) * size_of::<layout::GpuPhoton>() as u64;
            if bytes > plan.needs.largest_buffer {
                plan.needs.largest_buffer = bytes;
                plan.needs.largest_name = "the photon map (caustics.photons x caustics.passes)";
            }
        }
        let gpu = Gpu::shared(adapter, &plan.needs)?;
        let pipelines = Pipelines::compile(
            &gpu,
            &variant,
            plan.lists.as_ref(),
            scene.render.adaptive.is_some(),
        )?;
        let buffers = Buffers::upload(&gpu, &encoded, &plan, &pipelines.bind_group_layout);
        gpu.take_error()?;
        let mut renderer = Self {
            gpu,
            encoded,
            pipelines,
            buffers,
            eye: scene.camera.eye,
            tile: plan.tile,
            adaptive: scene.render.adaptive,
            accel,
            setup_seconds: 0.0,
            plan,
            photon_map: None,
        };
        if let Some(p) = &photon_plan {
            renderer.load_photons(p, options.photon_progress.unwrap_or(&|_| {}))?;
        }
        // Drivers such as lavapipe compile the pipeline on its first
        // dispatch: one pixel traced here makes that part of the set-up,
        // not of the first render's time.
        renderer.trace_tile(0, 0, 1, 1)?;
        if let (Some(a), Some(p)) = (renderer.adaptive, &renderer.pipelines.trace_marked) {
            // And the second pass's pipeline, on one marked pixel.
            let pending = renderer.submit_marked(0, &[0], a.max_samples, p);
            renderer.finish_tile(pending)?;
        }
        renderer.setup_seconds = start.elapsed().as_secs_f64();
        Ok(renderer)
    }

    /// Shoots `plan`'s photons and uploads the buffers again with their map.
    fn load_photons(
        &mut self,
        plan: &crate::photon::Plan,
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<(), Error> {
        let map = self.shoot_photons(plan, progress)?;
        let (photons, cells, grid, dims) = super::photon::map_records(&map, self.eye);
        let bytes = (photons.len() * size_of::<layout::GpuPhoton>()) as u64;
        let offered = self.gpu.device.limits().max_storage_buffer_binding_size;
        if bytes > offered {
            return Err(GpuError::Limit {
                adapter: self.adapter_name(),
                limit: "max_storage_buffer_binding_size",
                needed: bytes,
                offered,
                what: "the photon map",
                advice: "use fewer caustics.photons or passes",
            }
            .into());
        }
        self.encoded.photons = photons;
        self.encoded.cells = cells;
        self.encoded.params.photon_grid = grid;
        self.encoded.params.photon_dims = dims;
        self.buffers = Buffers::upload(
            &self.gpu,
            &self.encoded,
            &self.plan,
            &self.pipelines.bind_group_layout,
        );
        self.photon_map = Some(map);
        self.gpu.take_error()
    }

    /// Makes the renderer draw `scene`, a frame of the scene it was made
    /// for: the same objects, materials and lights, another camera and
    /// other light positions and intensities (an animation's frame). The
    /// camera-relative records are encoded again and written into the
    /// existing buffers; device, pipelines and buffers stay. A scene of
    /// another structure is refused.
    pub fn set_frame(&mut self, scene: &Scene) -> Result<(), Error> {
        fn bytes_of<T: bytemuck::Pod>(v: &[T]) -> &[u8] {
            bytemuck::cast_slice(v)
        }
        let encoded = encode_with(scene, self.accel, &|_, _| {});
        let e = &self.encoded;
        let same = encoded.objects.len() == e.objects.len()
            && encoded.lights.len() == e.lights.len()
            && encoded.nodes.len() == e.nodes.len()
            && encoded.vertices.len() == e.vertices.len()
            && bytes_of(&encoded.materials) == bytes_of(&e.materials)
            && bytes_of(&encoded.prims) == bytes_of(&e.prims)
            && encoded.bvh == e.bvh
            && scene.render.adaptive == self.adaptive
            && encoded.params.samples == e.params.samples;
        if !same {
            return Err(Error::Setting {
                key: "frame".into(),
                message: "a frame may change only the camera and the lights' positions and \
                          intensities"
                    .into(),
            });
        }
        let queue = &self.gpu.queue;
        let b = &self.buffers;
        let write = |buffer: &wgpu::Buffer, bytes: &[u8]| {
            if !bytes.is_empty() {
                queue.write_buffer(buffer, 0, bytes);
            }
        };
        write(&b.objects, bytemuck::cast_slice(&encoded.objects));
        write(&b.lights, bytemuck::cast_slice(&encoded.lights));
        write(&b.nodes, bytemuck::cast_slice(&encoded.nodes));
        write(&b.vertices, bytemuck::cast_slice(&encoded.vertices));
        if let Some(a) = &mut self.buffers.accel {
            a.rebuild(&self.gpu, &encoded, &self.buffers.vertices);
        }
        self.encoded = encoded;
        self.eye = scene.camera.eye;
        self.gpu.take_error()?;
        // The lights moved: the photons are shot again for this frame.
        if self.photon_map.is_some()
            && let Some(p) = crate::photon::plan(scene)
        {
            self.load_photons(&p, &|_| {})?;
        }
        Ok(())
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

    /// The adapter's driver and its version, as `vitrum info` shows them
    /// (Mesa's lavapipe: "llvmpipe Mesa 25.0.7-2~bpo12+1 (LLVM 19.1.4)").
    pub fn driver(&self) -> String {
        let info = self.gpu.adapter.get_info();
        format!("{} {}", info.driver, info.driver_info)
            .trim()
            .to_string()
    }

    /// Whether this renderer and `other` run on one device with the same
    /// compiled pipelines (a second renderer of a scene variant compiles
    /// nothing: docs/gpu.md, "Dispatch").
    pub fn shares_pipelines_with(&self, other: &GpuRenderer) -> bool {
        std::sync::Arc::ptr_eq(&self.gpu, &other.gpu)
            && std::sync::Arc::ptr_eq(&self.pipelines, &other.pipelines)
    }

    /// The tile side actually used.
    pub fn tile(&self) -> u32 {
        self.tile
    }

    /// Waits for `submission` (or everything submitted, `None`).
    fn wait(&self, submission: Option<wgpu::SubmissionIndex>) -> Result<(), Error> {
        self.gpu
            .device
            .poll(wgpu::PollType::Wait {
                submission_index: submission,
                timeout: None,
            })
            .map_err(|e| GpuError::Readback(format!("waiting for the GPU: {e}")))?;
        self.gpu.take_error()
    }

    /// Maps `buffer`, copies its first `len` bytes out and unmaps it.
    pub(super) fn read(&self, buffer: &wgpu::Buffer, len: u64) -> Result<Vec<u8>, Error> {
        let (tx, rx) = std::sync::mpsc::channel();
        buffer.map_async(wgpu::MapMode::Read, ..len, move |r| {
            let _ = tx.send(r);
        });
        self.wait(None)?;
        Self::take_mapped(buffer, len, &rx)
    }

    /// The bytes of a buffer whose mapping has been waited for.
    fn take_mapped(
        buffer: &wgpu::Buffer,
        len: u64,
        rx: &std::sync::mpsc::Receiver<Result<(), wgpu::BufferAsyncError>>,
    ) -> Result<Vec<u8>, Error> {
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

    /// Submits the trace and resolve of one tile into tile slot `slot`, with
    /// the copy of its pixels to the slot's readback buffer, and asks for
    /// that buffer's mapping.
    fn submit_tile(&self, slot: usize, tile: Tile) -> Pending {
        let p = self.encoded.params;
        let params = GpuParams {
            tile_x: tile.x,
            tile_y: tile.y,
            tile_w: tile.w,
            tile_h: tile.h,
            ..p
        };
        let groups = trace_groups(tile.w, tile.h, p.samples);
        self.submit(slot, &params, &self.pipelines.trace, groups, tile)
    }

    /// Writes `params` into slot `slot`, traces with `trace` over `groups`
    /// workgroups, resolves the `tile.w * tile.h` pixels, copies them to
    /// the slot's readback buffer and asks for its mapping.
    fn submit(
        &self,
        slot: usize,
        params: &GpuParams,
        trace: &wgpu::ComputePipeline,
        groups: u32,
        tile: Tile,
    ) -> Pending {
        let queue = &self.gpu.queue;
        let buffers = &self.buffers.slots[slot];
        queue.write_buffer(&buffers.params, 0, bytemuck::bytes_of(params));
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
            pass.set_bind_group(0, &buffers.bind_group, &[]);
            pass.set_pipeline(trace);
            pass.dispatch_workgroups(groups, 1, 1);
            pass.set_pipeline(&self.pipelines.resolve);
            pass.dispatch_workgroups((tile.w * tile.h).div_ceil(layout::WORKGROUP_SIZE), 1, 1);
        }
        let bytes = u64::from(tile.w * tile.h) * size_of::<GpuPixel>() as u64;
        encoder.copy_buffer_to_buffer(&buffers.pixels, 0, &buffers.readback, 0, bytes);
        let submission = queue.submit([encoder.finish()]);
        let (tx, rx) = std::sync::mpsc::channel();
        buffers
            .readback
            .map_async(wgpu::MapMode::Read, ..bytes, move |r| {
                let _ = tx.send(r);
            });
        Pending {
            slot,
            tile,
            bytes,
            submission,
            mapped: rx,
        }
    }

    /// Waits for a submitted tile and reads its packed pixels back.
    fn finish_tile(&self, pending: Pending) -> Result<Vec<u8>, Error> {
        self.wait(Some(pending.submission))?;
        Self::take_mapped(
            &self.buffers.slots[pending.slot].readback,
            pending.bytes,
            &pending.mapped,
        )
    }

    /// Traces and resolves one tile and reads its packed pixels back.
    fn trace_tile(&self, tx: u32, ty: u32, tw: u32, th: u32) -> Result<Vec<u8>, Error> {
        let pending = self.submit_tile(
            0,
            Tile {
                x: tx,
                y: ty,
                w: tw,
                h: th,
            },
        );
        self.finish_tile(pending)
    }

    /// Renders the whole image, tile by tile with [`IN_FLIGHT`] tiles
    /// submitted ahead; `pixel_data` keeps the per-pixel extras too.
    pub fn render_with(
        &self,
        progress: Option<crate::render::Progress>,
        pixel_data: bool,
    ) -> Result<Render, Error> {
        self.render_region(None, progress, pixel_data)
    }

    /// Renders `region` of the image (`None`: all of it), tile by tile with
    /// [`IN_FLIGHT`] tiles submitted ahead; the image is the region's size.
    pub fn render_region(
        &self,
        region: Option<crate::render::Region>,
        progress: Option<crate::render::Progress>,
        pixel_data: bool,
    ) -> Result<Render, Error> {
        let start = Instant::now();
        let p = self.encoded.params;
        let full = crate::render::Region::full(p.width, p.height);
        let region = region.unwrap_or(full);
        if !region.fits(full.width, full.height) {
            return Err(Error::Setting {
                key: "region".into(),
                message: format!(
                    "{region:?} is empty or not inside the {}x{} image",
                    full.width, full.height
                ),
            });
        }
        // Adaptive antialiasing's first pass also covers the pixels around
        // the region, whose colours its edge is judged against.
        let target = region;
        let region = match self.adaptive {
            Some(_) => crate::render::adaptive_pass_region(region, full.width, full.height),
            None => region,
        };
        let (w, h) = (region.width, region.height);
        let mut rgb8 = crate::image::blank_rgb8(w, h)?;
        let mut data =
            (pixel_data || self.adaptive.is_some()).then(|| PixelData::with_len(rgb8.len() / 3));
        let mut tiles = Vec::new();
        for y in (region.y..region.y + h).step_by(self.tile as usize) {
            for x in (region.x..region.x + w).step_by(self.tile as usize) {
                tiles.push(Tile {
                    x,
                    y,
                    w: self.tile.min(region.x + w - x),
                    h: self.tile.min(region.y + h - y),
                });
            }
        }
        let (mut rays, mut shadow) = (0u64, 0u64);
        let mut queued = std::collections::VecDeque::new();
        let mut next = tiles.into_iter().enumerate();
        loop {
            while queued.len() < IN_FLIGHT {
                let Some((k, tile)) = next.next() else { break };
                queued.push_back(self.submit_tile(k % IN_FLIGHT, tile));
            }
            let Some(pending) = queued.pop_front() else {
                break;
            };
            let Tile {
                x: tx,
                y: ty,
                w: tw,
                h: th,
            } = pending.tile;
            let raw = self.finish_tile(pending)?;
            let rays_before = rays;
            let tile_pixels: &[GpuPixel] = bytemuck::cast_slice(&raw);
            // The tile's rows are packed (tw pixels each): place them in the image.
            for row in 0..th as usize {
                for col in 0..tw as usize {
                    let px = &tile_pixels[row * tw as usize + col];
                    let at = (ty - region.y) as usize * w as usize
                        + row * w as usize
                        + (tx - region.x) as usize
                        + col;
                    rgb8[at * 3..at * 3 + 3].copy_from_slice(&px.rgba.to_le_bytes()[..3]);
                    rays += u64::from(px.rays);
                    shadow += u64::from(px.shadow);
                    if let Some(d) = data.as_mut() {
                        d.hdr[at] = px.hdr;
                        d.rays[at] = px.rays;
                        d.deepest[at] = u8::try_from(px.deepest).unwrap_or(u8::MAX);
                        d.samples[at] = (p.samples * p.samples) as u16;
                    }
                }
            }
            if let Some(f) = progress {
                f(crate::render::Tick {
                    pixels: u64::from(tw * th),
                    rays: rays - rays_before,
                });
            }
        }
        let mut primary = region.pixels() * u64::from(p.samples * p.samples);
        let (mut w, mut h) = (w, h);
        if let Some(a) = self.adaptive {
            let first = data.take().expect("kept for the marks");
            let (pixels, d, more) = self.refine_marked(a, region, target, &rgb8, &first)?;
            rgb8 = pixels;
            data = pixel_data.then_some(d);
            primary += more.primary;
            rays += more.primary + more.secondary + more.shadow;
            shadow += more.shadow;
            (w, h) = (target.width, target.height);
        }
        Ok(Render {
            image: Image::from_rgb8(w, h, rgb8),
            rays: RayCounts {
                primary,
                secondary: rays.saturating_sub(primary + shadow),
                shadow,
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
    pub fn render(&self, progress: Option<crate::render::Progress>) -> Result<Render, Error> {
        self.render_with(progress, false)
    }
}

impl GpuRenderer {
    /// Adaptive antialiasing's second pass (docs/model.md §5.8), as the
    /// CPU's `refine_marked`: the marked pixels of `target`, from the first
    /// pass over `pass`, compacted into a list and traced on the
    /// `max_samples` grid by `trace_marked`, `IN_FLIGHT` chunks at a time.
    fn refine_marked(
        &self,
        a: crate::scene::Adaptive,
        pass: crate::render::Region,
        target: crate::render::Region,
        first: &[u8],
        first_data: &PixelData,
    ) -> Result<(Vec<u8>, PixelData, RayCounts), Error> {
        let (mut pixels, mut data, marked) =
            crate::render::adaptive_start(a.threshold, pass, target, first, first_data)?;
        let n = a.max_samples;
        let pipeline = self
            .pipelines
            .trace_marked
            .as_ref()
            .expect("compiled for an adaptive scene");
        // As many marked pixels per dispatch as a tile's sample buffer holds.
        let per = ((self.tile * self.tile) / (n * n)).max(1) as usize;
        let mut more = RayCounts::default();
        let mut queued = std::collections::VecDeque::new();
        let mut chunks = marked.chunks(per).enumerate();
        loop {
            while queued.len() < IN_FLIGHT {
                let Some((k, chunk)) = chunks.next() else {
                    break;
                };
                let slot = k % IN_FLIGHT;
                let list: Vec<u32> = chunk.iter().map(|&(_, x, y)| x | y << 16).collect();
                queued.push_back((chunk, self.submit_marked(slot, &list, n, pipeline)));
            }
            let Some((chunk, pending)) = queued.pop_front() else {
                break;
            };
            let raw = self.finish_tile(pending)?;
            let done: &[GpuPixel] = bytemuck::cast_slice(&raw);
            for (&(dst, _, _), px) in chunk.iter().zip(done) {
                pixels[dst * 3..dst * 3 + 3].copy_from_slice(&px.rgba.to_le_bytes()[..3]);
                data.hdr[dst] = px.hdr;
                data.rays[dst] = data.rays[dst].saturating_add(px.rays);
                data.deepest[dst] =
                    data.deepest[dst].max(u8::try_from(px.deepest).unwrap_or(u8::MAX));
                data.samples[dst] = (1 + n * n) as u16;
                more.primary += u64::from(n * n);
                more.shadow += u64::from(px.shadow);
                more.secondary += u64::from(px.rays) - u64::from(n * n) - u64::from(px.shadow);
            }
        }
        Ok((pixels, data, more))
    }

    /// Submits one chunk of marked pixels into tile slot `slot`: their
    /// list, `trace_marked` over their `n x n` samples, `resolve` and the
    /// copy out, as `submit_tile` does for a tile.
    fn submit_marked(
        &self,
        slot: usize,
        list: &[u32],
        n: u32,
        pipeline: &wgpu::ComputePipeline,
    ) -> Pending {
        let count = list.len() as u32;
        let params = GpuParams {
            tile_x: 0,
            tile_y: 0,
            tile_w: count,
            tile_h: 1,
            samples: n,
            ..self.encoded.params
        };
        let buffers = &self.buffers.slots[slot];
        self.gpu
            .queue
            .write_buffer(&buffers.marked, 0, bytemuck::cast_slice(list));
        let groups = (count * n * n).div_ceil(layout::WORKGROUP_SIZE);
        let tile = Tile {
            x: 0,
            y: 0,
            w: count,
            h: 1,
        };
        self.submit(slot, &params, pipeline, groups, tile)
    }
}

/// A rectangle of the image traced as one dispatch.
#[derive(Clone, Copy, Debug)]
struct Tile {
    x: u32,
    y: u32,
    w: u32,
    h: u32,
}

/// A tile submitted and not yet read back.
struct Pending {
    slot: usize,
    tile: Tile,
    bytes: u64,
    submission: wgpu::SubmissionIndex,
    mapped: std::sync::mpsc::Receiver<Result<(), wgpu::BufferAsyncError>>,
}

/// Renders `scene` on the GPU: setup, then the tiled render.
pub fn render(scene: &Scene, options: &GpuOptions) -> Result<Render, Error> {
    let renderer = GpuRenderer::new(scene, options)?;
    renderer.render_region(options.region, options.progress, options.pixel_data)
}

//! The photon pass of `shadows = "caustics"` on the GPU (docs/model.md
//! §6.5): shaders/photon.wgsl shoots the shared plan's photons in runs, the
//! host sorts what they kept by photon and order (so the map does not
//! depend on the order lanes ran in), sorts them into the same grid as the
//! CPU's map, and the trace kernel gathers from it (shaders/shared/
//! photon_map.wgsl).

use glam::DVec3;
use wgpu::util::DeviceExt;

use super::error::GpuError;
use super::layout::{GpuCone, GpuPhoton, GpuPhotonOut};
use super::render::GpuRenderer;
use crate::Error;
use crate::photon::{Photon, PhotonMap, Plan};

/// Storage bindings the photon pass adds, in group 1.
pub(super) const PHOTON_BINDINGS: u32 = 4;

/// Photons per dispatch of the pass, before any halving.
const RUN: u32 = 1 << 16;

/// Records the pass may keep per photon of a run before the run is shot
/// again in halves.
const KEPT_PER_PHOTON: u64 = 4;

const PASS: &str = include_str!("../../shaders/photon.wgsl");

impl GpuRenderer {
    /// Shoots `plan` on the device and returns its photon map.
    pub(super) fn shoot_photons(
        &self,
        plan: &Plan,
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<PhotonMap, Error> {
        let device = &self.gpu.device;
        let source = format!("{}\n{PASS}", self.pipelines.source);
        let (pipeline, group_layout) = self.extra_pipeline(
            "photon pass",
            &source,
            "shoot_photons",
            &[true, false, false, true],
        )?;

        let f = |v: DVec3, w: f32| {
            let v = v.as_vec3();
            [v.x, v.y, v.z, w]
        };
        let mut base = 0u32;
        let cones: Vec<GpuCone> = plan
            .cones
            .iter()
            .map(|c| {
                let g = GpuCone {
                    origin: f(c.origin - self.eye, c.cos_max as f32),
                    axis: f(c.axis, 0.0),
                    u: f(c.u, 0.0),
                    v: f(c.v, 0.0),
                    power: f(c.power, 0.0),
                    count: c.count,
                    first: c.first as u32,
                    base,
                    _pad: 0,
                };
                base += c.count;
                g
            })
            .collect();
        use wgpu::BufferUsages as U;
        let cone_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("photon cones"),
            contents: bytemuck::cast_slice(&cones),
            usage: U::STORAGE,
        });
        let capacity = u64::from(RUN) * KEPT_PER_PHOTON;
        let out_bytes = capacity * size_of::<GpuPhotonOut>() as u64;
        let buffer = |label: &str, size: u64, usage: U| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage,
                mapped_at_creation: false,
            })
        };
        let out = buffer("photons out", out_bytes, U::STORAGE | U::COPY_SRC);
        let kept = buffer("photons kept", 16, U::STORAGE | U::COPY_DST | U::COPY_SRC);
        let job = buffer("photon job", 16, U::STORAGE | U::COPY_DST);
        let readback = buffer("photons readback", out_bytes, U::MAP_READ | U::COPY_DST);
        let kept_readback = buffer("photons kept readback", 16, U::MAP_READ | U::COPY_DST);
        let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("photon bind group"),
            layout: &group_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: cone_buffer.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: out.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: kept.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: job.as_entire_binding(),
                },
            ],
        });
        // Slot 0's params: the photon pass reads the scene's settings.
        let params = self.encoded.params;
        let slot = &self.buffers.slots[0];
        self.gpu
            .queue
            .write_buffer(&slot.params, 0, bytemuck::bytes_of(&params));

        let per_pass = plan.per_pass as u32;
        let total = plan.per_pass * u64::from(plan.passes());
        let mut kept_all: Vec<(u32, u32, Photon)> = Vec::new();
        let mut start = 0u64;
        let mut run = RUN;
        while start < total {
            let count = (total - start).min(u64::from(run)) as u32;
            let words = [start as u32, count, per_pass, cones.len() as u32];
            self.gpu
                .queue
                .write_buffer(&job, 0, bytemuck::cast_slice(&words));
            self.gpu
                .queue
                .write_buffer(&kept, 0, bytemuck::cast_slice(&[0u32; 4]));
            let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("photon pass"),
            });
            {
                let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("photon pass"),
                    timestamp_writes: None,
                });
                pass.set_pipeline(&pipeline);
                pass.set_bind_group(0, &slot.bind_group, &[]);
                pass.set_bind_group(1, &group, &[]);
                pass.dispatch_workgroups(count.div_ceil(64), 1, 1);
            }
            encoder.copy_buffer_to_buffer(&kept, 0, &kept_readback, 0, 16);
            encoder.copy_buffer_to_buffer(&out, 0, &readback, 0, out_bytes);
            self.gpu.queue.submit([encoder.finish()]);
            let n = bytemuck::cast_slice::<u8, u32>(&self.read(&kept_readback, 16)?)[0];
            if u64::from(n) > capacity {
                // More kept than the buffer holds: shoot this run again in halves.
                run = (run / 2).max(1);
                if count == 1 {
                    return Err(GpuError::Reported(format!(
                        "one photon kept {n} records, more than the pass holds ({capacity})"
                    ))
                    .into());
                }
                continue;
            }
            let len = u64::from(n) * size_of::<GpuPhotonOut>() as u64;
            if len > 0 {
                let raw = self.read(&readback, len)?;
                for r in bytemuck::cast_slice::<u8, GpuPhotonOut>(&raw) {
                    let p = DVec3::new(r.p[0].into(), r.p[1].into(), r.p[2].into()) + self.eye;
                    kept_all.push((
                        r.dir[3].to_bits(),
                        r.power[3].to_bits() & 0xffff,
                        Photon {
                            p,
                            dir: glam::Vec3::new(r.dir[0], r.dir[1], r.dir[2]),
                            power: glam::Vec3::new(r.power[0], r.power[1], r.power[2]),
                            pass: r.power[3].to_bits() >> 16,
                            travelled: r.p[3],
                        },
                    ));
                }
            }
            progress(u64::from(count));
            start += u64::from(count);
        }
        kept_all.sort_by_key(|&(index, seq, _)| (index, seq));
        let photons = kept_all.into_iter().map(|(_, _, p)| p).collect();
        Ok(PhotonMap::build(photons, plan))
    }
}

/// A unit vector as two snorm16 of its octahedron encoding (Cigolle et
/// al. 2014), x in the low half: the WGSL's `unpack2x16snorm` reads it.
pub(super) fn octahedron(v: glam::Vec3) -> u32 {
    let sign = |x: f32| if x >= 0.0 { 1.0 } else { -1.0 };
    let l1 = v.x.abs() + v.y.abs() + v.z.abs();
    let (mut x, mut y) = (v.x / l1, v.y / l1);
    if v.z < 0.0 {
        (x, y) = ((1.0 - y.abs()) * sign(x), (1.0 - x.abs()) * sign(y));
    }
    let snorm = |x: f32| ((x.clamp(-1.0, 1.0) * 32767.0).round() as i16) as u16 as u32;
    snorm(x) | (snorm(y) << 16)
}

/// The map as the trace kernel reads it: its photons relative to `eye`;
/// the buckets' starts followed by each pass's `r^2` and `1 / (pi r^2 K)`
/// (f32 bits); and the grid's corner, cell and buckets for `GpuParams`.
pub(super) fn map_records(
    map: &PhotonMap,
    eye: DVec3,
) -> (Vec<GpuPhoton>, Vec<u32>, [f32; 4], [u32; 4]) {
    let radii = map.radii();
    let k = radii.len() as f64;
    let photons = map
        .photons()
        .iter()
        .map(|ph| {
            let q = (ph.p - eye).as_vec3();
            GpuPhoton {
                p: [q.x, q.y, q.z],
                dir: octahedron(ph.dir),
                power: [ph.power.x, ph.power.y, ph.power.z],
                pass_index: ph.pass,
            }
        })
        .collect();
    let (lo, cell, mask, start) = map.grid();
    let mut cells = start.to_vec();
    for &r in radii {
        cells.push(((r * r) as f32).to_bits());
        cells.push(((1.0 / (std::f64::consts::PI * r * r * k)) as f32).to_bits());
    }
    let l = (lo - eye).as_vec3();
    let grid = [l.x, l.y, l.z, cell as f32];
    // The gather's reach a hair wider than the largest radius, so that f32
    // rounding of the query's cells never misses a cell the host put a
    // photon within reach in.
    let reach = radii[0] * (1.0 + 1e-4);
    let dims = if map.photons().is_empty() {
        [0; 4]
    } else {
        [mask, 1, 0, (reach as f32).to_bits()]
    };
    (photons, cells, grid, dims)
}

#[cfg(test)]
mod tests {
    use super::octahedron;
    use glam::Vec3;

    /// The WGSL's decoding, on the CPU.
    fn decode(u: u32) -> Vec3 {
        let s = |h: u32| f32::from(h as u16 as i16) / 32767.0;
        let (x, y) = (s(u & 0xffff).max(-1.0), s(u >> 16).max(-1.0));
        let z = 1.0 - x.abs() - y.abs();
        let t = (-z).max(0.0);
        let sign = |v: f32| if v >= 0.0 { 1.0 } else { -1.0 };
        Vec3::new(x - t * sign(x), y - t * sign(y), z).normalize()
    }

    #[test]
    fn octahedron_encoding_keeps_a_direction_to_a_ten_thousandth() {
        for v in [
            Vec3::X,
            -Vec3::Z,
            Vec3::new(0.3, -0.5, -0.8).normalize(),
            Vec3::new(-1e-6, 1.0, -1e-3).normalize(),
            Vec3::new(0.0, 0.0, 1.0),
        ] {
            let d = decode(octahedron(v));
            assert!((d - v).length() < 1e-4, "{v} came back as {d}");
        }
    }
}
